#version 330 core
// @texture 2048x1024
// @alpha data
// Earth: low-frequency 3D noise thresholded into sea and land by fraction (the land's share of
// the sphere's area, exact through @level) and transition (edge sharpness); deep and shallow
// blues, greens and browns by moisture and latitude, white polar caps.
// Alpha is the water mask (1 on open sea), for the renderer's specular highlights.
#include "lib/noise.glsl"
#include "lib/shape.glsl"
#include "lib/level.glsl"

uniform int u_seed;            // @param 0..99999 = 2 "Seed"
uniform int u_octaves;         // @param 1..10 = 6 "Octaves"
uniform float u_lacunarity;    // @param 1.5..3 = 2.0 "Lacunarity"
uniform float u_gain;          // @param 0.2..0.8 = 0.5 "Gain"
uniform float u_frequency;     // @param 0.5..6 = 1.6 "Base frequency"
uniform float u_fraction;      // @param 0..1 = 0.32 "Land share"
uniform float u_level;         // @level fraction
uniform int u_measure;         // 1 while the cache measures the field for u_level
uniform float u_transition;    // @param 0.001..0.2 = 0.012 "Coast transition"
uniform float u_cap_size;      // @param 0..60 = 16 "Polar cap radius (degrees)"
uniform float u_cap_wobble;    // @param 0..0.5 = 0.3 "Polar cap edge noise (share of radius)"
uniform vec3 u_deep;           // @param = (0.03, 0.12, 0.40) color "Deep sea"
uniform vec3 u_shallow;        // @param = (0.08, 0.40, 0.66) color "Shallow sea"
uniform vec3 u_green;          // @param = (0.20, 0.44, 0.14) color "Forest"
uniform vec3 u_brown;          // @param = (0.66, 0.53, 0.32) color "Desert"

in vec2 v_uv;
out vec4 f_color;

void main() {
    vec3 dir = sphere_dir(v_uv);
    float sigma = fbm_sigma(u_octaves, u_gain);
    float height = to_uniform(fbm(dir * u_frequency, u_octaves, u_lacunarity, u_gain, u_seed),
        sigma);
    if (u_measure != 0) {
        f_color = level_field(height);
        return;
    }
    // u_level is where this seed's field leaves exactly `fraction` of the area above it.
    float level = u_level;
    float land = threshold(height, level, u_transition);

    vec3 sea = mix(u_deep, u_shallow, smoothstep(level - 0.15, level, height));
    // Deserts where it is dry: near 25 degrees of latitude and where moisture noise is low.
    float lat = abs(degrees(latitude(v_uv)));
    float moisture = fbm(dir * 3.0, 4, 2.0, 0.5, u_seed + 13) / sigma;
    float dry = smoothstep(0.35, 0.9, exp(-pow((lat - 24.0) / 12.0, 2.0)) - 0.45 * moisture);
    vec3 ground = mix(u_green, u_brown, dry);
    ground = mix(ground, vec3(0.42, 0.40, 0.36), smoothstep(0.97, 0.995, height));  // mountains
    ground = mix(ground, vec3(0.35, 0.38, 0.3), smoothstep(55.0, 70.0, lat));     // tundra
    ground *= 0.85 + 0.3 * to_uniform(fbm(dir * 24.0, 3, 2.0, 0.5, u_seed + 7), sigma);
    vec3 colour = mix(sea, ground, land);

    float edge_noise = clamp(0.5 * fbm(dir * 6.0, 4, 2.0, 0.5, u_seed + 41) / sigma, -1.0, 1.0);
    float radius = radians(u_cap_size) * (1.0 + u_cap_wobble * edge_noise);
    float caps = max(cap(dir, vec3(0.0, 1.0, 0.0), radius, 0.01),
                     cap(dir, vec3(0.0, -1.0, 0.0), radius, 0.01));
    caps *= step(0.001, u_cap_size);
    colour = mix(colour, vec3(0.93, 0.95, 0.97), caps);
    f_color = vec4(colour, (1.0 - land) * (1.0 - caps));
}

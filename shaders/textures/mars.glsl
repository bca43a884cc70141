#version 330 core
// @texture 2048x1024
// Mars: a rusty red-brown palette from several 3D noise samples at each texel's direction,
// darker maria-like regions, and white polar caps whose edge is perturbed by noise.
#include "lib/noise.glsl"
#include "lib/shape.glsl"

uniform int u_seed;            // @param 0..99999 = 4 "Seed"
uniform int u_octaves;         // @param 1..10 = 6 "Octaves"
uniform float u_lacunarity;    // @param 1.5..3 = 2.0 "Lacunarity"
uniform float u_gain;          // @param 0.2..0.8 = 0.5 "Gain"
uniform float u_frequency;     // @param 0.5..8 = 2.2 "Base frequency"
uniform float u_maria;         // @param 0..1 = 0.35 "Dark region share"
uniform float u_cap_size;      // @param 0..60 = 13 "Polar cap radius (degrees)"
uniform float u_cap_wobble;    // @param 0..0.5 = 0.3 "Polar cap edge noise (share of radius)"
uniform vec3 u_light;          // @param = (0.80, 0.47, 0.27) color "Highlands"
uniform vec3 u_rust;           // @param = (0.62, 0.28, 0.14) color "Rust"
uniform vec3 u_dark;           // @param = (0.30, 0.16, 0.11) color "Maria"

in vec2 v_uv;
out vec4 f_color;

void main() {
    vec3 dir = sphere_dir(v_uv);
    float sigma = fbm_sigma(u_octaves, u_gain);
    float regions = to_uniform(fbm(dir * u_frequency, u_octaves, u_lacunarity, u_gain, u_seed),
        sigma);
    float detail = fbm(dir * u_frequency * 6.0, u_octaves, u_lacunarity, u_gain, u_seed + 17);
    float dust = perlin(dir * u_frequency * 2.5, u_seed + 29);

    vec3 colour = mix(u_rust, u_light, smoothstep(-0.25, 0.35, detail + 0.6 * dust));
    float maria = coverage(regions, u_maria, 0.08);
    colour = mix(colour, u_dark, maria * (0.55 + 0.45 * smoothstep(-0.3, 0.3, detail)));
    colour *= 0.9 + 0.2 * to_uniform(detail, sigma);

    float edge_noise = clamp(0.5 * fbm(dir * 6.0, 4, 2.0, 0.5, u_seed + 41) / sigma, -1.0, 1.0);
    float radius = radians(u_cap_size) * (1.0 + u_cap_wobble * edge_noise);
    float caps = max(cap(dir, vec3(0.0, 1.0, 0.0), radius, 0.01),
                     cap(dir, vec3(0.0, -1.0, 0.0), radius * 0.8, 0.01));
    caps *= step(0.001, u_cap_size);
    colour = mix(colour, vec3(0.95, 0.94, 0.92), caps);
    f_color = vec4(colour, 1.0);
}

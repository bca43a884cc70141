#version 330 core
// @texture 1024x512
// @alpha data
// The Milky Way: a faint cloud from three high-frequency noise samples along a great-circle
// band, and a dark dust lane from noise turbulence of that circle. RGB is the glow, alpha the
// dust's opacity (the sky pass dims the stars behind it). Smooth, so half the sky's resolution.
#include "lib/noise.glsl"
#include "lib/shape.glsl"

uniform int u_seed;          // @param 0..99999 = 11 "Seed"
uniform float u_tilt;        // @param -90..90 = 58 "Band tilt (degrees)"
uniform float u_heading;     // @param 0..360 = 35 "Band heading (degrees)"
uniform float u_width;       // @param 0.02..0.6 = 0.17 "Band half-width"
uniform float u_intensity;   // @param 0..2 = 0.5 "Intensity"
uniform float u_dust;        // @param 0..1 = 0.85 "Dust lane darkness"
uniform float u_dust_width;  // @param 0..0.3 = 0.07 "Dust lane half-width"
uniform vec3 u_color;        // @param = (0.8, 0.82, 0.92) color "Glow colour"

in vec2 v_uv;
out vec4 f_color;

void main() {
    vec3 dir = sphere_dir(v_uv);
    float tilt = radians(u_tilt);
    float heading = radians(u_heading);
    vec3 normal = vec3(sin(tilt) * cos(heading), cos(tilt), sin(tilt) * sin(heading));
    vec3 centre = normalize(cross(normal, vec3(sin(heading), 0.0, -cos(heading))));
    float h = dot(dir, normal);  // sine of the angle to the band's great circle
    float band = exp(-h * h / (u_width * u_width));
    float bulge = exp(-2.5 * (1.0 - dot(dir, centre)));

    float cloud = 0.5 + 0.5 * (0.5 * perlin(dir * 7.0, u_seed) + 0.3 * perlin(dir * 15.0, u_seed + 1)
        + 0.2 * perlin(dir * 31.0, u_seed + 2));
    cloud = smoothstep(0.25, 0.8, cloud);
    float glow = band * (0.25 + 0.75 * cloud) * (0.55 + 0.9 * bulge) * u_intensity;

    // The dust lane: the band's circle (h = 0) displaced by turbulence, so its edge is ragged.
    float lane = h + (turbulence(dir * 5.0, 4, 2.0, 0.5, u_seed + 3) - 0.25) * 0.6 * u_width;
    float wisps = turbulence(dir * 11.0, 3, 2.0, 0.55, u_seed + 7);
    float dust = (1.0 - smoothstep(0.0, u_dust_width, abs(lane))) * smoothstep(0.05, 0.35, wisps);
    dust *= u_dust * (0.4 + 0.6 * band);
    f_color = vec4(u_color * glow, dust);
}

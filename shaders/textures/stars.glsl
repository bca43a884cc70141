#version 330 core
// @texture 2048x1024
// Distant stars: several offset samples of sparse dot noise, taken at the sky direction of each
// texel (equirectangular), so the field is seamless and stars stay round on the dome.
#include "lib/shape.glsl"
#include "lib/stars.glsl"

uniform vec2 u_resolution;
uniform int u_seed;          // @param 0..99999 = 7 "Seed"
uniform float u_density;     // @param 0..1 = 0.6 "Density (stars per cell)"
uniform float u_brightness;  // @param 0..4 = 1.8 "Brightness"
uniform float u_size;        // @param 0.5..4 = 0.8 "Star radius (texels)"
uniform float u_tint;        // @param 0..1 = 0.45 "Colour variation"

in vec2 v_uv;
out vec4 f_color;

const int LAYERS = 3;
const float FREQUENCY[LAYERS] = float[](14.0, 23.0, 37.0);
const float GAIN[LAYERS] = float[](1.0, 0.55, 0.3);

// A different orientation per layer, so that the lattices of the layers never line up.
mat3 layer_rotation(int layer) {
    float a = 0.9 + 1.7 * float(layer);
    float c = cos(a);
    float s = sin(a);
    mat3 yaw = mat3(c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c);
    mat3 pitch = mat3(1.0, 0.0, 0.0, 0.0, c, s, 0.0, -s, c);
    return yaw * pitch;
}

void main() {
    vec3 dir = sphere_dir(v_uv);
    float texel = TAU / u_resolution.x;  // the angle of one texel at the equator
    vec3 colour = vec3(0.0);
    for (int i = 0; i < LAYERS; ++i) {
        vec3 p = layer_rotation(i) * dir * FREQUENCY[i];
        float radius = min(u_size * texel * FREQUENCY[i], 0.3);  // in lattice cells
        int seed = u_seed * 3 + i;
        float star = dot_noise(p, u_density, radius, seed);
        vec3 tint = mix(vec3(1.0, 0.72, 0.5), vec3(0.62, 0.76, 1.0), dot_tint(p, seed));
        colour += star * GAIN[i] * mix(vec3(1.0), tint, u_tint);
    }
    f_color = vec4(colour * u_brightness, 1.0);
}

#version 330 core
// @texture 2048x1024
// The skydome: the stars seen through the Milky Way's dust, plus its glow. A little seeded
// dither keeps the faint glow from banding in 8 bits.
#include "lib/hash.glsl"

uniform sampler2D u_stars;     // @input stars
uniform sampler2D u_milkyway;  // @input milkyway
uniform int u_seed;            // @param 0..99999 = 5 "Dither seed"
uniform float u_star_gain;     // @param 0..4 = 1 "Star gain"
uniform float u_glow_gain;     // @param 0..4 = 1 "Milky Way gain"

in vec2 v_uv;
out vec4 f_color;

void main() {
    vec3 stars = textureLod(u_stars, v_uv, 0.0).rgb;
    vec4 milkyway = textureLod(u_milkyway, v_uv, 0.0);
    vec3 colour = stars * u_star_gain * (1.0 - milkyway.a)
        + milkyway.rgb * u_glow_gain * (1.0 - 0.6 * milkyway.a);
    float dither = hash33(ivec3(gl_FragCoord.xy, 0), u_seed).x - 0.5;
    f_color = vec4(colour + dither / 255.0, 1.0);
}

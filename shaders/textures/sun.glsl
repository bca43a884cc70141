#version 330 core
// @texture 512x512
// The Sun: a polygon from cos, floor and length whose sides are drawn out into rays towards
// its vertices, plus a core and a glow; the shape is in alpha, a warm colour in RGB.
#include "lib/hash.glsl"
#include "lib/shape.glsl"

uniform int u_seed;            // @param 0..99999 = 1 "Seed (ray lengths)"
uniform int u_rays;            // @param 3..48 = 12 "Rays"
uniform float u_sharpness;     // @param 1..64 = 10 "Ray sharpness"
uniform float u_ray_length;    // @param 0.05..1 = 0.55 "Ray length"
uniform float u_core;          // @param 0.02..0.5 = 0.14 "Core radius"
uniform float u_glow;          // @param 0..1 = 0.5 "Glow"
uniform vec3 u_color;          // @param = (1.0, 0.78, 0.42) color "Colour"

in vec2 v_uv;
out vec4 f_color;

void main() {
    vec2 p = v_uv * 2.0 - 1.0;
    float r = length(p);
    float a = atan(p.y, p.x) + PI;
    float sector = TAU / float(u_rays);
    // The polygon: cos(angle to the nearest vertex) is 1 at a vertex, cos(sector / 2) between.
    float k = floor(0.5 + a / sector);
    float polygon = cos(k * sector - a);
    float towards_vertex = (polygon - cos(0.5 * sector)) / (1.0 - cos(0.5 * sector));
    float ray = pow(clamp(towards_vertex, 0.0, 1.0), u_sharpness);
    float jitter = 0.7 + 0.3 * hash11(int(mod(k, float(u_rays))), u_seed);
    float outside = max(r - u_core, 0.0);
    ray *= exp(-outside / (u_ray_length * jitter * 0.35));

    float core = 1.0 - smoothstep(u_core * 0.85, u_core, r);
    // A narrow bright corona keeps the core's edge continuous, the glow spreads wider.
    float glow = 0.6 * exp(-outside * 30.0) + u_glow * exp(-outside * 6.0);
    float alpha = core + (1.0 - core) * (glow + 0.8 * ray);
    alpha *= 1.0 - smoothstep(0.85, 1.0, r);  // nothing reaches the quad's edge
    vec3 colour = mix(u_color, vec3(1.0, 0.98, 0.92), core + 0.5 * glow);
    f_color = vec4(colour, clamp(alpha, 0.0, 1.0));
}

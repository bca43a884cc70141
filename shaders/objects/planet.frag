#version 330 core
// Per-fragment Phong shading of a planet (or, with CLOUDS, of its cloud shell), lit by the sun.
// The relief's normal is evaluated here, per fragment, from the same noise that displaces the
// vertices: interpolating per-vertex normals showed the sphere's grid of facets close up.
// Close up, noise finer than the texture adds ground detail (albedo and bump); the atmosphere
// (`scattered_light`) hazes the ground towards the horizon and at the limb.
#include "lib/phong.glsl"
#include "lib/shadow.glsl"
#include "lib/noise.glsl"
#include "relief.glsl"

in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
in vec3 v_object;

uniform sampler2D u_texture;
uniform mat4 u_model;
uniform vec3 u_camera_pos;
uniform vec3 u_light_dir;     // towards the sun
uniform vec3 u_light_color;
uniform vec3 u_ambient_light;
uniform float u_ambient;
uniform float u_diffuse;
uniform float u_specular;
uniform float u_shininess;
uniform vec3 u_atmosphere;    // scattering colour (black: no atmosphere)
uniform float u_shell;        // atmosphere shell radius, in planet radii
uniform float u_depth;        // its optical depth scale, in planet radii
uniform float u_opacity;

out vec4 f_color;

// Octaves of noise from just under the texture's resolution down to pebbles, each faded out
// before it gets smaller than a pixel, so that a planet seen from space does not shimmer.
const int DETAIL_OCTAVES = 5;
const float DETAIL_FREQUENCY = 150.0;  // per planet radius: the 2048-texel texture's limit

float ground_detail(vec3 p) {
    float width = length(fwidth(p));
    float h = 0.0;
    float f = DETAIL_FREQUENCY;
    float a = 1.0;
    for (int i = 0; i < DETAIL_OCTAVES; ++i) {
        float visible = 1.0 - smoothstep(0.08, 0.3, width * f);
        h += a * visible * perlin(p * f, 71 + i);
        f *= 2.0;
        a *= 0.5;
    }
    return h;
}

// Bump mapping from screen-space derivatives of a height field (Mikkelsen 2010).
vec3 bump(vec3 N, vec3 pos, float height) {
    vec3 dx = dFdx(pos);
    vec3 dy = dFdy(pos);
    vec3 r1 = cross(dy, N);
    vec3 r2 = cross(N, dx);
    float det = dot(dx, r1);
    vec3 grad = sign(det) * (dFdx(height) * r1 + dFdy(height) * r2);
    return normalize(abs(det) * N - grad);
}

void main() {
    vec3 N = normalize(v_normal);
    vec3 V = normalize(u_camera_pos - v_world);
    vec3 L = normalize(u_light_dir);
    vec4 tex = texture(u_texture, v_uv);
    Material m = Material(u_ambient, u_diffuse, u_specular, u_shininess);
#ifdef CLOUDS
    vec3 colour = phong(N, L, V, tex.rgb, m, u_ambient_light, u_light_color);
    f_color = vec4(colour, tex.a * u_opacity);
#else
#ifdef SHADOW_CASTER  // the shadow map's program: depth only, the rest is dead code
    f_color = vec4(0.0);
    return;
#endif
    N = normalize(mat3(u_model) * relief_normal(normalize(v_object)));
    float sun = sun_light(v_world, N, L);  // the relief's normal: bumps do not cast
    float radius = length(u_model[0].xyz);
    vec3 centre = u_model[3].xyz;
    float detail = ground_detail(v_object);
    vec3 albedo = tex.rgb * (1.0 + 0.25 * detail);
    // Bump height in world units: slopes of about the same steepness at every octave.
    N = bump(N, v_world, detail * radius * 0.25 / DETAIL_FREQUENCY);
    vec3 colour = phong(N, L, V, albedo, m, u_ambient_light, u_light_color * sun);
    float dist = length(v_world - u_camera_pos);
    float amount;
    vec3 haze = scattered_light(u_camera_pos, -V, dist, centre, radius, radius * u_shell, L,
                                u_atmosphere, u_light_color, u_depth, amount);
    // The haze both dims the ground behind it and glows.
    colour = colour * (1.0 - 0.6 * amount) + haze;
    f_color = vec4(colour, u_opacity);
#endif
}

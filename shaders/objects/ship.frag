#version 330 core
// Flat-shaded, Phong-lit ships coloured by part (0 hull, 1 engine, 2 joint, 3 wing, 4 dome).
// Each ship's colours vary a little around the scheme; engines and the dome glow on their own.
#include "lib/phong.glsl"
#include "lib/shadow.glsl"

in vec3 v_world;
in vec3 v_normal;
flat in int v_part;
flat in float v_variation;
flat in float v_opacity;
in float v_height;

uniform vec3 u_camera_pos;
uniform vec3 u_light_dir;
uniform vec3 u_light_color;
uniform vec3 u_ambient_light;
uniform vec3 u_hull_color;    // @param ships.hull_color = (0.72, 0.74, 0.78) color "Hull colour"
uniform vec3 u_wing_color;    // @param ships.wing_color = (0.45, 0.49, 0.56) color "Wing colour"
uniform vec3 u_engine_color;  // @param ships.engine_color = (0.95, 0.25, 0.18) color "Engine colour"
uniform vec3 u_accent_color;  // @param ships.accent_color = (0.4, 1.0, 0.55) color "Accent colour"
uniform float u_ambient;      // @param ships.ambient 0..4 = 1.0 "Ship ambient (ka)"
uniform float u_diffuse;      // @param ships.diffuse 0..4 = 1.0 "Ship diffuse (kd)"
uniform float u_specular;     // @param ships.specular 0..4 = 0.6 "Ship specular (ks)"
uniform float u_shininess;    // @param ships.shininess 1..256 = 32.0 "Ship shininess (n)"
uniform float u_engine_glow;  // @param ships.engine_glow 0..4 = 0.35 "Engine glow"
uniform float u_color_variation;  // @param ships.color_variation 0..1 = 0.3 "Colour variation per ship"

out vec4 f_color;

vec3 part_colour(int part, bool below) {
    if (part == 1 || (part == 4 && below)) return u_engine_color;
    if (part == 2) return mix(u_hull_color, u_wing_color, 0.5) * 0.7;
    if (part == 3) return u_wing_color;
    if (part == 4) return u_accent_color;
    return u_hull_color;
}

void main() {
#ifdef SHADOW_CASTER  // the shadow map's program: depth only, the rest is dead code
    f_color = vec4(0.0);
    return;
#endif
    // Flat shading: the mesh has one normal per triangle, so this is constant over a face.
    vec3 N = normalize(v_normal);
    if (!gl_FrontFacing) N = -N;
    vec3 V = normalize(u_camera_pos - v_world);
    vec3 L = normalize(u_light_dir);
    // The dome is mirrored under the hull with the rest of the ship: there it is a glowing
    // drive in the engine colour, on top the cockpit in the accent colour.
    bool below = v_height < 0.0;
    vec3 albedo = part_colour(v_part, below);
    // Per-ship variation: brightness and a slight warm/cool shift, centred on the scheme.
    float s = (v_variation - 0.5) * u_color_variation;
    albedo *= 1.0 + s;
    albedo += vec3(s, 0.0, -s) * 0.25;
    albedo = clamp(albedo, 0.0, 1.0);
    Material m = Material(u_ambient, u_diffuse, u_specular, u_shininess);
    vec3 light = u_light_color * sun_light(v_world, N, L);
    vec3 colour = phong(N, L, V, albedo, m, u_ambient_light, light);
    // Engines, the drive and the lit glass dome glow, so saucers read even against the light.
    if (v_part == 1 || (v_part == 4 && below)) colour += u_engine_color * u_engine_glow;
    else if (v_part == 4) colour += u_accent_color * u_engine_glow * 0.6;
    f_color = vec4(colour, v_opacity);
}

#version 330 core
// Per-fragment Phong shading of a planet (or, with CLOUDS, of its cloud shell), lit by the sun.
// A fresnel rim in the atmosphere colour makes the lit limb glow.
#include "lib/phong.glsl"

in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;

uniform sampler2D u_texture;
uniform vec3 u_camera_pos;
uniform vec3 u_light_dir;     // towards the sun
uniform vec3 u_light_color;
uniform vec3 u_ambient_light;
uniform float u_ambient;
uniform float u_diffuse;
uniform float u_specular;
uniform float u_shininess;
uniform vec3 u_atmosphere;    // rim colour (black: none)
uniform float u_opacity;

out vec4 f_color;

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
    vec3 colour = phong(N, L, V, tex.rgb, m, u_ambient_light, u_light_color);
    float rim = pow(1.0 - max(dot(N, V), 0.0), 3.0);
    // The rim glows where sunlight scatters: on the day side and a little past the terminator.
    float day = smoothstep(-0.25, 0.4, dot(N, L));
    colour += u_atmosphere * u_light_color * rim * day;
    f_color = vec4(colour, u_opacity);
#endif
}

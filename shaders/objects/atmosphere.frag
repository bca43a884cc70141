#version 330 core
// Added on top (ONE, ONE): the glow of the atmosphere along the view ray where it misses the
// planet — the bright limb seen from space, the sky glow over the horizon seen from the
// ground. Where the ray hits the planet the ground is nearer and hides this fragment; the
// planet's own shader adds the haze in front of the ground.
#include "lib/phong.glsl"

in vec3 v_world;

uniform vec3 u_camera_pos;
uniform vec3 u_light_dir;
uniform vec3 u_light_color;
uniform vec3 u_center;
uniform float u_radius;       // the planet's mean surface
uniform float u_shell;        // the shell's outer radius
uniform float u_depth;        // optical depth scale, in planet radii
uniform vec3 u_atmosphere;
uniform float u_opacity;

out vec4 f_color;

void main() {
    vec3 dir = normalize(v_world - u_camera_pos);
    float amount;
    vec3 glow = scattered_light(u_camera_pos, dir, 1e9, u_center, u_radius, u_shell,
                                normalize(u_light_dir), u_atmosphere, u_light_color, u_depth,
                                amount);
    f_color = vec4(glow * u_opacity, 1.0);
}

#version 330 core
// Stars and the Milky Way, sampled by direction from the equirectangular sky texture (the
// bake's sphere_dir convention), so the dome shows no seam and no pinch at the poles.
in vec3 v_direction;

uniform sampler2D u_texture;
uniform float u_opacity;

out vec4 f_color;

const float TAU = 6.28318530718;
const float PI = 3.14159265359;

void main() {
    vec3 d = normalize(v_direction);
    float u = atan(-d.z, d.x) / TAU;  // in (-0.5, 0.5]
    float v = 0.5 + asin(clamp(d.y, -1.0, 1.0)) / PI;
    // Two parametrisations of u, cut at different meridians: take the derivatives of the one
    // that is continuous here, so mip selection does not jump at the seam.
    float u0 = fract(u);
    float u1 = u;
    vec2 du = vec2(dFdx(u0), dFdy(u0));
    vec2 du1 = vec2(dFdx(u1), dFdy(u1));
    if (dot(du1, du1) < dot(du, du)) du = du1;
    vec3 colour = textureGrad(u_texture, vec2(u0, v), vec2(du.x, dFdx(v)), vec2(du.y, dFdy(v))).rgb;
    f_color = vec4(colour * u_opacity, 1.0);
}

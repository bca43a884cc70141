#version 330 core
// The colour grade, last in the post chain: exposure, a soft shoulder above u_knee (the
// rgba16f frame goes past 1 near the sun and the engines), contrast around mid-grey,
// saturation, a lift/gain tint for the shadows and the highlights, and a vignette.
in vec2 v_uv;

uniform sampler2D u_scene;
uniform vec2 u_resolution;
uniform float u_opacity;
uniform float u_exposure;    // @param 0.25..4.0 = 1.05 "Exposure"
uniform float u_knee;        // @param 0.5..1.0 = 0.85 "Shoulder start"
uniform float u_contrast;    // @param 0.5..2.0 = 1.08 "Contrast"
uniform float u_saturation;  // @param 0.0..2.0 = 1.1 "Saturation"
uniform vec3 u_shadows;      // @param = (0.02, 0.018, 0.035) color "Shadow lift (added)"
uniform vec3 u_highlights;   // @param = (1.0, 0.97, 0.92) color "Highlight gain"
uniform float u_vignette;    // @param 0.0..1.0 = 0.35 "Vignette strength"
uniform float u_vignette_size;  // @param 0.2..1.5 = 0.85 "Vignette radius"

out vec4 f_color;

vec3 shoulder(vec3 c) {
    vec3 over = max(c - u_knee, 0.0);
    float room = 1.0 - u_knee;
    return min(c, vec3(u_knee)) + room * (1.0 - exp(-over / room));
}

void main() {
    vec3 scene = texture(u_scene, v_uv).rgb;
    vec3 c = shoulder(scene * u_exposure);
    c = (c - 0.5) * u_contrast + 0.5;
    float luma = dot(c, vec3(0.2126, 0.7152, 0.0722));
    c = mix(vec3(luma), c, u_saturation);
    c = u_shadows * (1.0 - c) + c * u_highlights;
    // The vignette follows the frame's aspect: a circle, not an ellipse.
    vec2 p = (v_uv - 0.5) * vec2(u_resolution.x / u_resolution.y, 1.0);
    float fall = smoothstep(u_vignette_size, u_vignette_size * 0.35, length(p));
    c *= mix(1.0 - u_vignette, 1.0, fall);
    f_color = vec4(mix(scene, clamp(c, 0.0, 1.0), u_opacity), 1.0);
}

#version 330 core
// Lens flare: instance 0 is the glare on the sun, instances 1..flare.ghosts the ghosts along the
// line from the sun through the screen's centre. No vertex buffer: gl_VertexID makes a quad.
// How much of the sun is visible is measured here, per vertex, from FLARE_SAMPLES depth samples
// over the sun's disc (a copy of the scene's depth): no query, no read back to the CPU.
#define FLARE_SAMPLES 32

uniform mat4 u_view;
uniform mat4 u_proj;
uniform vec3 u_center;        // the sun's centre (as the sun quad is placed)
uniform float u_radius;       // the sun's own radius at that distance, world units
uniform sampler2D u_depth;    // the scene's depth, resolved to one sample per pixel
uniform float u_spacing;      // @param flare.spacing 0..2 = 0.38 "Ghost spacing (sun-to-centre lengths)"
uniform float u_ghost_size;   // @param flare.ghost_size 0..1 = 0.06 "Ghost size (share of the height)"
uniform float u_size_spread;  // @param flare.size_spread 0..1 = 0.6 "Ghost size spread"
uniform float u_glare_size;   // @param flare.glare_size 0..2 = 0.35 "Glare size (share of the height)"

out vec2 v_uv;                // [-1, 1]^2 over the quad
flat out float v_visible;     // visible share of the sun's disc
flat out int v_index;         // 0: glare, i: ghost i

float visible_share(vec3 sun_ndc, vec2 radius_ndc) {
    float seen = 0.0;
    for (int i = 0; i < FLARE_SAMPLES; ++i) {
        // A Vogel spiral: even cover of the disc with no pattern aligned to the pixel grid.
        float r = sqrt((float(i) + 0.5) / float(FLARE_SAMPLES));
        float a = float(i) * 2.39996323;
        vec2 p = sun_ndc.xy + vec2(cos(a), sin(a)) * r * radius_ndc;
        vec2 uv = p * 0.5 + 0.5;
        bool inside = all(greaterThanEqual(uv, vec2(0.0))) && all(lessThanEqual(uv, vec2(1.0)));
        // Off screen counts as hidden, so the flare fades as the sun leaves the view.
        if (inside && texture(u_depth, uv).r >= sun_ndc.z * 0.5 + 0.5) seen += 1.0;
    }
    return seen / float(FLARE_SAMPLES);
}

void main() {
    vec2 corner = vec2(float(gl_VertexID & 1), float((gl_VertexID >> 1) & 1)) * 2.0 - 1.0;
    vec4 clip = u_proj * u_view * vec4(u_center, 1.0);
    v_uv = corner;
    v_index = gl_InstanceID;
    v_visible = 0.0;
    gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
    if (clip.w <= 0.0) return;  // behind the camera: a degenerate quad, nothing drawn
    vec3 sun = clip.xyz / clip.w;
    vec2 radius_ndc = vec2(u_proj[0][0], u_proj[1][1]) * u_radius / clip.w;
    v_visible = visible_share(sun, radius_ndc);
    float aspect = u_proj[1][1] / u_proj[0][0];
    vec2 centre = sun.xy;
    float size = u_glare_size;
    if (gl_InstanceID > 0) {
        float i = float(gl_InstanceID);
        centre = sun.xy * (1.0 - i * u_spacing);
        size = u_ghost_size * (1.0 + u_size_spread * (2.0 * fract(i * 0.618034) - 1.0));
    }
    // Sizes are shares of the screen height: x is scaled down by the aspect ratio.
    gl_Position = vec4(centre + corner * vec2(size / aspect, size) * 2.0, 0.0, 1.0);
}

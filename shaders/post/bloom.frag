#version 330 core
// Bloom (a post object in every scene file): the light above u_threshold spread wide and
// added back. The wide blur is free: the post chain builds the frame's mip levels, and each
// level 1..6 here is read with four taps (a tent over twice its texel), weighted to fall off.
in vec2 v_uv;

uniform sampler2D u_scene;
uniform float u_opacity;
uniform float u_threshold;  // @param 0.0..4.0 = 1.0 "Threshold"
uniform float u_knee;       // @param 0.01..1.0 = 0.35 "Soft knee"
uniform float u_intensity;  // @param 0.0..3.0 = 0.6 "Intensity"
uniform float u_spread;     // @param 0.2..1.0 = 0.72 "Spread (weight of each wider level)"
uniform vec3 u_tint;        // @param = (1.0, 0.92, 0.85) color "Tint"

out vec4 f_color;

// What of a colour is above the threshold, with a soft knee below it (no hard edge).
vec3 bright(vec3 c) {
    float level = max(c.r, max(c.g, c.b));
    float soft = clamp(level - u_threshold + u_knee, 0.0, 2.0 * u_knee);
    soft = soft * soft / (4.0 * u_knee + 1e-5);
    float over = max(soft, level - u_threshold);
    return c * over / max(level, 1e-5);
}

vec3 level_tent(float lod) {
    vec2 texel = exp2(lod) / vec2(textureSize(u_scene, 0));
    vec3 sum = vec3(0.0);
    sum += textureLod(u_scene, v_uv + vec2(-texel.x, -texel.y), lod).rgb;
    sum += textureLod(u_scene, v_uv + vec2(texel.x, -texel.y), lod).rgb;
    sum += textureLod(u_scene, v_uv + vec2(-texel.x, texel.y), lod).rgb;
    sum += textureLod(u_scene, v_uv + vec2(texel.x, texel.y), lod).rgb;
    return sum * 0.25;
}

void main() {
    vec3 base = texture(u_scene, v_uv).rgb;
    vec3 glow = vec3(0.0);
    float weight = 1.0, total = 0.0;
    for (int lod = 1; lod <= 6; ++lod) {
        glow += bright(level_tent(float(lod))) * weight;
        total += weight;
        weight *= u_spread;
    }
    f_color = vec4(base + glow / total * u_intensity * u_tint * u_opacity, 1.0);
}

// Shadows from the sun (sandbox/render/shadows.py): an orthographic depth map seen from the
// sun, fitted to the part of the view near the camera; soft edges by percentage-closer
// filtering (4x4 taps of the hardware's 2x2 comparison filter).
uniform sampler2DShadow u_shadow_map;
uniform mat4 u_shadow_matrix;    // world -> the map's clip space (orthographic: w = 1)
uniform float u_shadow_texel;    // world units per texel of the map
uniform float u_shadow_bias;     // shadows.bias, in texels (0 for planets: their map has none)
uniform float u_shadow_softness; // shadows.softness: PCF radius, in texels
uniform float u_shadow_strength; // shadows.strength: 0 no shadow, 1 no direct light at all

// The share of direct sunlight reaching `world` (surface normal N, L towards the sun).
float sun_light(vec3 world, vec3 N, vec3 L) {
    if (u_shadow_strength <= 0.0) return 1.0;
    // Normal offset, larger at grazing light where acne starts; a nudge towards the sun for
    // the depth. Both in texels, so they follow the map's resolution and fit.
    float cosine = clamp(dot(N, L), 0.0, 1.0);
    float sine = sqrt(1.0 - cosine * cosine);
    vec3 p = world + (N * (0.5 + 1.5 * sine) + L) * u_shadow_bias * u_shadow_texel;
    vec3 s = (u_shadow_matrix * vec4(p, 1.0)).xyz;
    // Fade out towards the map's border, so its edge never shows as a line.
    float edge = max(abs(s.x), abs(s.y));
    if (edge >= 1.0 || s.z >= 1.0) return 1.0;
    vec3 uvz = s * 0.5 + 0.5;
    vec2 step = vec2(u_shadow_softness / 1.5) / vec2(textureSize(u_shadow_map, 0));
    float lit = 0.0;
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x)
            lit += texture(u_shadow_map, vec3(uvz.xy + (vec2(x, y) - 1.5) * step, uvz.z));
    lit = mix(lit / 16.0, 1.0, smoothstep(0.85, 1.0, edge));
    return 1.0 - u_shadow_strength * (1.0 - lit);
}

// A nebula far out in deep space (scenes/03_deep_space.toml's "nebula"): written in
// Shadertoy's convention (mainImage, iResolution, iTime, iChannel0 = "scene") and run as it
// would be pasted there, plus the sandbox's standard uniforms: the camera's matrices, to
// march the view ray through a cloud of noise, and the scene's depth, so that ships in
// front hide it. The cloud glows in two colours and dims what lies behind it.
#include "lib/noise.glsl"

uniform mat4 u_view;
uniform mat4 u_proj;
uniform vec3 u_camera_pos;
uniform sampler2D u_depth;
uniform float u_near;
uniform float u_far;
uniform float u_opacity;
uniform vec3 u_centre;     // @param nebula.centre -2000..2000 = (-260.0, 90.0, -420.0) "Centre"
uniform float u_radius;    // @param nebula.radius 10..1000 = 230.0 "Radius"
uniform float u_density;   // @param nebula.density 0..0.2 = 0.022 "Density"
uniform float u_glow;      // @param nebula.glow 0..0.2 = 0.03 "Glow"
uniform vec3 u_inner;      // @param nebula.inner = (0.95, 0.35, 0.55) color "Inner colour"
uniform vec3 u_outer;      // @param nebula.outer = (0.15, 0.45, 0.9) color "Outer colour"
uniform float u_scale;     // @param nebula.scale 0.001..0.05 = 0.008 "Noise frequency"
uniform float u_drift;     // @param nebula.drift 0..5 = 0.6 "Drift (units/s)"
uniform int u_steps;       // @param nebula.steps 4..96 = 24 "March steps"

// The distance along `dir` to what the scene drew at this pixel (far plane: nothing).
float scene_distance(vec2 uv, vec3 dir) {
    float depth = texture(u_depth, uv).r;
    if (depth >= 1.0) return 1e9;
    float z = 2.0 * u_near * u_far / (u_far + u_near - (2.0 * depth - 1.0) * (u_far - u_near));
    vec3 forward = -vec3(u_view[0][2], u_view[1][2], u_view[2][2]);
    return z / max(dot(dir, forward), 1e-3);
}

float density(vec3 p) {
    vec3 q = (p - u_centre) / u_radius;
    float falloff = 1.0 - smoothstep(0.35, 1.0, length(q));
    if (falloff <= 0.0) return 0.0;
    vec3 drift = vec3(iTime * u_drift, 0.0, iTime * u_drift * 0.3);
    // Billows: fBm pushed through a threshold, then squared, so the cloud has gaps and edges.
    float n = fbm((p + drift) * u_scale, 3, 2.2, 0.55, 7);
    float cloud = max(n * 1.8 + 0.15 - 0.5 * length(q), 0.0);
    return cloud * cloud * 3.0 * falloff;
}

void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec2 uv = fragCoord / iResolution.xy;
    vec3 scene = texture(iChannel0, uv).rgb;
    vec4 far = inverse(u_proj * u_view) * vec4(uv * 2.0 - 1.0, 1.0, 1.0);
    vec3 dir = normalize(far.xyz / far.w - u_camera_pos);
    // The ray's span inside the nebula's sphere, cut short by the scene's geometry.
    vec3 oc = u_camera_pos - u_centre;
    float b = dot(oc, dir);
    float disc = b * b - (dot(oc, oc) - u_radius * u_radius);
    if (disc <= 0.0 || u_opacity <= 0.0) {
        fragColor = vec4(scene, 1.0);
        return;
    }
    float root = sqrt(disc);
    float t0 = max(-b - root, 0.0);
    float t1 = min(-b + root, scene_distance(uv, dir));
    vec3 light = vec3(0.0);
    float transmittance = 1.0;
    if (t1 > t0) {
        float step = (t1 - t0) / float(u_steps);
        // A per-pixel offset along the ray hides the steps' banding (a hash: no noise in time).
        float jitter = fract(sin(dot(fragCoord, vec2(12.9898, 78.233))) * 43758.5453);
        for (int i = 0; i < u_steps; ++i) {
            vec3 p = u_camera_pos + dir * (t0 + (float(i) + jitter) * step);
            float d = density(p) * u_density * u_opacity;
            if (d <= 0.0) continue;
            float r = length(p - u_centre) / u_radius;
            vec3 colour = mix(u_inner, u_outer, smoothstep(0.1, 0.9, r));
            light += transmittance * colour * d * step * (u_glow / u_density);
            transmittance *= exp(-d * step);
        }
    }
    fragColor = vec4(scene * transmittance + light, 1.0);
}

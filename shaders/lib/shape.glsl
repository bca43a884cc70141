// Shape helpers for bake passes: thresholds, circles and polar caps, sphere directions.

#define PI 3.14159265359
#define TAU 6.28318530718

// The intro's threshold: 0 below `level - transition`, 1 above `level + transition`.
float threshold(float n, float level, float transition) {
    return smoothstep(level - transition, level + transition, n);
}

// For `u` uniform in [0, 1] (see to_uniform): a mask covering `fraction` of the area.
float coverage(float u, float fraction, float transition) {
    return threshold(u, 1.0 - fraction, transition);
}

// 1 inside a circle, 0 outside, with a soft edge of half-width `edge`.
float circle(vec2 p, vec2 centre, float radius, float edge) {
    return 1.0 - smoothstep(radius - edge, radius + edge, length(p - centre));
}

// A spherical cap around `pole`: `radius` and `edge` are angles in radians.
float cap(vec3 dir, vec3 pole, float radius, float edge) {
    float angle = acos(clamp(dot(dir, pole), -1.0, 1.0));
    return 1.0 - smoothstep(radius - edge, radius + edge, angle);
}

// Latitude in radians (-PI/2 at v = 0, +PI/2 at v = 1) of an equirectangular texel.
float latitude(vec2 uv) {
    return (uv.y - 0.5) * PI;
}

// The unit direction of an equirectangular texel, y up. u = 0 and u = 1 meet at the same
// meridian, so anything sampled at this direction is seamless and does not smear at the poles.
vec3 sphere_dir(vec2 uv) {
    float lon = uv.x * TAU;
    float lat = latitude(uv);
    return vec3(cos(lat) * cos(lon), sin(lat), -cos(lat) * sin(lon));
}

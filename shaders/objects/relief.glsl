// A planet's relief (thesis 5.5): the unit sphere displaced along its normal by 3D Perlin
// noise, one low-frequency sample and three high-frequency ones (octave ratios 1, 2, 4 and
// amplitudes 1, 1/2, 1/4 of u_detail). Shared by planet.vert (which moves the vertices) and
// planet.frag (which takes the normal per fragment, so the mesh's facets never show).
// Needs lib/noise.glsl.

uniform float u_relief;       // low-frequency amplitude, in planet radii
uniform float u_relief_freq;  // low-frequency frequency, per planet radius
uniform float u_detail;       // high-frequency amplitude, in planet radii
uniform float u_detail_freq;  // frequency of the first high-frequency sample
uniform int u_relief_seed;

float relief_height(vec3 n) {
    float h = u_relief * perlin(n * u_relief_freq, u_relief_seed);
    h += u_detail * perlin(n * u_detail_freq, u_relief_seed + 1);
    h += u_detail * 0.5 * perlin(n * u_detail_freq * 2.0, u_relief_seed + 2);
    h += u_detail * 0.25 * perlin(n * u_detail_freq * 4.0, u_relief_seed + 3);
    return h;
}

vec3 relief_surface(vec3 n) {
    return n * (1.0 + relief_height(n));
}

// The displaced surface's normal at unit direction n, from finite differences along a tangent
// frame that never degenerates (crossed with the axis least aligned with n).
vec3 relief_normal(vec3 n) {
    vec3 axis = abs(n.y) < 0.9 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
    vec3 t1 = normalize(cross(axis, n));
    vec3 t2 = cross(n, t1);
    const float EPS = 0.002;
    vec3 p = relief_surface(n);
    vec3 pa = relief_surface(normalize(n + EPS * t1));
    vec3 pb = relief_surface(normalize(n + EPS * t2));
    return normalize(cross(pa - p, pb - p));
}

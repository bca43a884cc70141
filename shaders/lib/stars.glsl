// Sparse dot noise: at most one round dot per lattice cell, for star fields.
#include "hash.glsl"

// Dots on the sphere of radius |p|: a cell holds a dot with probability `density`; the dot sits
// on the sphere and 1.5 `radius` (where the profile has faded) from the cell's faces, so
// testing the cell of `p` alone is enough. Returns the dot's brightness in [0, 1] times a Gaussian profile of `radius`.
float dot_noise(vec3 p, float density, float radius, int seed) {
    ivec3 cell = ivec3(floor(p));
    vec3 h = hash33(cell, seed);
    vec3 k = hash33(cell, seed ^ 0x5bd1e995);
    if (k.x >= density) return 0.0;
    vec3 centre = normalize(vec3(cell) + h) * length(p);
    vec3 local = centre - vec3(cell);
    float margin = 1.5 * radius;
    if (any(lessThan(local, vec3(margin))) || any(greaterThan(local, vec3(1.0 - margin)))) {
        return 0.0;
    }
    float d = length(p - centre) / radius;
    // Many faint dots, few bright ones, as with real stars.
    float brightness = 0.15 + 0.85 * k.y * k.y * k.y;
    return brightness * exp(-4.0 * d * d);
}

// A per-dot value in [0, 1) (for colour tint), constant over the dot of dot_noise().
float dot_tint(vec3 p, int seed) {
    return hash33(ivec3(floor(p)), seed ^ 0x27d4eb2f).x;
}

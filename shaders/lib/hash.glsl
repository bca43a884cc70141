// Seeded integer hashing: the same (cell, seed) gives the same bits on every GPU and driver,
// unlike the classic fract(sin(x) * 43758.5453) hash, whose precision varies between vendors.

// PCG3D (Jarzynski & Olano, "Hash Functions for GPU Rendering", 2020).
uvec3 pcg3d(uvec3 v) {
    v = v * 1664525u + 1013904223u;
    v.x += v.y * v.z;
    v.y += v.z * v.x;
    v.z += v.x * v.y;
    v ^= v >> 16u;
    v.x += v.y * v.z;
    v.y += v.z * v.x;
    v.z += v.x * v.y;
    return v;
}

// Three uniform values in [0, 1) for an integer lattice cell and a seed.
vec3 hash33(ivec3 cell, int seed) {
    uvec3 key = uvec3(cell) + uint(seed) * uvec3(0x9E3779B9u, 0x85EBCA6Bu, 0xC2B2AE35u);
    return vec3(pcg3d(key) >> 8u) * (1.0 / 16777216.0);
}

vec2 hash22(ivec2 cell, int seed) {
    return hash33(ivec3(cell, 0x2545F491), seed).xy;
}

float hash11(int n, int seed) {
    return hash33(ivec3(n, 0x68E31DA4, 0x1B56C4E9), seed).x;
}

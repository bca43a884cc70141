// Gradient (Perlin) noise in 2D and 3D, fBm and turbulence; every function takes a seed.
// perlin() returns values in about [-1, 1] with mean 0; fbm() is normalised to the same range.
#include "hash.glsl"

#define MAX_OCTAVES 16
// Standard deviation of perlin3() over space, measured (tests/gl/test_textures.py checks it):
// used by fbm_sigma() to turn fBm into an approximately uniform value for thresholds by area.
#define PERLIN3_SIGMA 0.2175

// A unit gradient, uniform on the sphere (no bias towards the cube's diagonals).
vec3 gradient3(ivec3 cell, int seed) {
    vec3 h = hash33(cell, seed);
    float z = h.x * 2.0 - 1.0;
    float a = h.y * 6.28318530718;
    float r = sqrt(max(0.0, 1.0 - z * z));
    return vec3(r * cos(a), r * sin(a), z);
}

vec2 gradient2(ivec2 cell, int seed) {
    float a = hash22(cell, seed).x * 6.28318530718;
    return vec2(cos(a), sin(a));
}

// Perlin's quintic fade: continuous second derivative, so no visible lattice creases.
vec3 fade(vec3 t) {
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
}

vec2 fade(vec2 t) {
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
}

float perlin(vec3 p, int seed) {
    ivec3 i = ivec3(floor(p));
    vec3 f = p - floor(p);
    vec3 w = fade(f);
    float n000 = dot(gradient3(i + ivec3(0, 0, 0), seed), f - vec3(0, 0, 0));
    float n100 = dot(gradient3(i + ivec3(1, 0, 0), seed), f - vec3(1, 0, 0));
    float n010 = dot(gradient3(i + ivec3(0, 1, 0), seed), f - vec3(0, 1, 0));
    float n110 = dot(gradient3(i + ivec3(1, 1, 0), seed), f - vec3(1, 1, 0));
    float n001 = dot(gradient3(i + ivec3(0, 0, 1), seed), f - vec3(0, 0, 1));
    float n101 = dot(gradient3(i + ivec3(1, 0, 1), seed), f - vec3(1, 0, 1));
    float n011 = dot(gradient3(i + ivec3(0, 1, 1), seed), f - vec3(0, 1, 1));
    float n111 = dot(gradient3(i + ivec3(1, 1, 1), seed), f - vec3(1, 1, 1));
    vec4 x = mix(vec4(n000, n010, n001, n011), vec4(n100, n110, n101, n111), w.x);
    vec2 y = mix(x.xz, x.yw, w.y);
    // Unit gradients peak at sqrt(3)/2: scale to about [-1, 1].
    return mix(y.x, y.y, w.z) * 1.1547;
}

float perlin(vec2 p, int seed) {
    ivec2 i = ivec2(floor(p));
    vec2 f = p - floor(p);
    vec2 w = fade(f);
    float n00 = dot(gradient2(i + ivec2(0, 0), seed), f - vec2(0, 0));
    float n10 = dot(gradient2(i + ivec2(1, 0), seed), f - vec2(1, 0));
    float n01 = dot(gradient2(i + ivec2(0, 1), seed), f - vec2(0, 1));
    float n11 = dot(gradient2(i + ivec2(1, 1), seed), f - vec2(1, 1));
    return mix(mix(n00, n10, w.x), mix(n01, n11, w.x), w.y) * 1.4142;
}

// Fractional Brownian motion: `octaves` layers, frequency x lacunarity and amplitude x gain
// per layer, each layer with its own seed so that layers do not line up.
float fbm(vec3 p, int octaves, float lacunarity, float gain, int seed) {
    float sum = 0.0;
    float amplitude = 1.0;
    float norm = 0.0;
    for (int i = 0; i < MAX_OCTAVES; ++i) {
        if (i >= octaves) break;
        sum += amplitude * perlin(p, seed + i * 101);
        norm += amplitude;
        amplitude *= gain;
        p *= lacunarity;
    }
    return sum / max(norm, 1e-6);
}

float fbm(vec2 p, int octaves, float lacunarity, float gain, int seed) {
    float sum = 0.0;
    float amplitude = 1.0;
    float norm = 0.0;
    for (int i = 0; i < MAX_OCTAVES; ++i) {
        if (i >= octaves) break;
        sum += amplitude * perlin(p, seed + i * 101);
        norm += amplitude;
        amplitude *= gain;
        p *= lacunarity;
    }
    return sum / max(norm, 1e-6);
}

// Turbulence: fBm of |noise|, creased where the noise crosses zero; in [0, 1].
float turbulence(vec3 p, int octaves, float lacunarity, float gain, int seed) {
    float sum = 0.0;
    float amplitude = 1.0;
    float norm = 0.0;
    for (int i = 0; i < MAX_OCTAVES; ++i) {
        if (i >= octaves) break;
        sum += amplitude * abs(perlin(p, seed + i * 101));
        norm += amplitude;
        amplitude *= gain;
        p *= lacunarity;
    }
    return sum / max(norm, 1e-6);
}

// Expected standard deviation of fbm(p3, octaves, _, gain, _): layers are independent.
float fbm_sigma(int octaves, float gain) {
    float sum = 0.0;
    float sum2 = 0.0;
    float amplitude = 1.0;
    for (int i = 0; i < MAX_OCTAVES; ++i) {
        if (i >= octaves) break;
        sum += amplitude;
        sum2 += amplitude * amplitude;
        amplitude *= gain;
    }
    return PERLIN3_SIGMA * sqrt(sum2) / max(sum, 1e-6);
}

// Approximately uniform in [0, 1] for a zero-mean, near-normal value with deviation `sigma`
// (normal CDF, tanh approximation, error < 0.001): thresholds on it select a share of area.
float to_uniform(float x, float sigma) {
    float z = x / sigma;
    return 0.5 + 0.5 * tanh(0.7978845608 * (z + 0.044715 * z * z * z));
}

// The Phong lighting model (thesis 3.4): I = Ia·ka + Id·kd·(N·L) + Is·ks·(V·R)^n.
// All vectors are unit length and point away from the surface: N the normal, L towards the
// light, V towards the eye. `ambient` is Ia, `light` is Id = Is (one white-ish sun).

struct Material {
    float ka;         // ambient reflectance
    float kd;         // diffuse reflectance
    float ks;         // specular reflectance
    float shininess;  // the exponent n
};

vec3 phong(vec3 N, vec3 L, vec3 V, vec3 albedo, Material m, vec3 ambient, vec3 light) {
    float lambert = max(dot(N, L), 0.0);
    vec3 R = reflect(-L, N);
    // No highlight on the far side: reflect() would still give one where N·L < 0.
    float highlight = lambert > 0.0 ? pow(max(dot(V, R), 0.0), m.shininess) : 0.0;
    return ambient * m.ka * albedo + light * (m.kd * lambert * albedo + m.ks * highlight);
}

// Sunlight scattered by a planet's atmosphere, a uniform-density shell of radius `shell`
// around a sphere at `centre` (the planet's mean surface has radius `radius`). The optical
// depth is the length of the view ray inside the shell over `depth` (in planet radii): thin
// over the disc seen from space, thick at the limb and along the ground towards the horizon.
// Brightest where the shell is sunlit and towards the sun (forward scattering). `amount` is
// the share of the light from behind that the haze scatters away (0..1).
vec3 scattered_light(vec3 eye, vec3 dir, float dist, vec3 centre, float radius, float shell,
                     vec3 L, vec3 colour, vec3 light, float depth, out float amount) {
    vec3 oc = eye - centre;
    float b = dot(oc, dir);
    float disc = b * b - (dot(oc, oc) - shell * shell);
    amount = 0.0;
    if (disc <= 0.0) return vec3(0.0);
    float root = sqrt(disc);
    float t0 = max(-b - root, 0.0);
    float t1 = min(-b + root, dist);
    float path = max(t1 - t0, 0.0);
    amount = 1.0 - exp(-path / (depth * radius));
    // Sunlit or not: the side of the planet the middle of the path lies over.
    vec3 mid = normalize(oc + dir * 0.5 * (t0 + t1));
    float day = smoothstep(-0.3, 0.25, dot(mid, L));
    float toward_sun = max(dot(dir, L), 0.0);
    float phase = 0.6 + 2.5 * pow(toward_sun, 6.0) + 6.0 * pow(toward_sun, 64.0);
    return colour * light * amount * day * phase;
}

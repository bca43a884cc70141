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

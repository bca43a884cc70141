/* glm's float32 matrix functions, step for step (glm/ext/matrix_transform.inl,
 * matrix_clip_space.inl: right-handed, depth -1..1). */
#include "render/camera.h"

#include <math.h>
#include <string.h>

double radians(double degrees) { return degrees * 0.01745329251994329576923690768489; }

static float dot3(const Vec3f a, const Vec3f b) {
    float x = a[0] * b[0], y = a[1] * b[1], z = a[2] * b[2];
    return x + y + z;
}

static void normalize3(Vec3f v) {
    float k = 1.0f / sqrtf(dot3(v, v)); /* glm::inversesqrt */
    v[0] *= k;
    v[1] *= k;
    v[2] *= k;
}

static void cross3(Vec3f out, const Vec3f x, const Vec3f y) {
    float a = x[1] * y[2] - y[1] * x[2];
    float b = x[2] * y[0] - y[2] * x[0];
    float c = x[0] * y[1] - y[0] * x[1];
    out[0] = a;
    out[1] = b;
    out[2] = c;
}

void vec3f_normalize(Vec3f out, const double v[3]) {
    out[0] = (float)v[0];
    out[1] = (float)v[1];
    out[2] = (float)v[2];
    normalize3(out);
}

void mat4_identity(Mat4 m) {
    memset(m, 0, sizeof(Mat4));
    m[0] = m[5] = m[10] = m[15] = 1.0f;
}

void mat4_translate(Mat4 m, const Vec3f v) {
    for (int r = 0; r < 4; ++r) {
        float a = m[r] * v[0], b = m[4 + r] * v[1], c = m[8 + r] * v[2];
        m[12 + r] = a + b + c + m[12 + r];
    }
}

void mat4_rotate(Mat4 m, double angle_rad, const Vec3f v) {
    float a = (float)angle_rad;
    float c = cosf(a), s = sinf(a);
    Vec3f axis = {v[0], v[1], v[2]};
    normalize3(axis);
    Vec3f temp = {(1.0f - c) * axis[0], (1.0f - c) * axis[1], (1.0f - c) * axis[2]};
    float R[3][3];
    R[0][0] = c + temp[0] * axis[0];
    R[0][1] = temp[0] * axis[1] + s * axis[2];
    R[0][2] = temp[0] * axis[2] - s * axis[1];
    R[1][0] = temp[1] * axis[0] - s * axis[2];
    R[1][1] = c + temp[1] * axis[1];
    R[1][2] = temp[1] * axis[2] + s * axis[0];
    R[2][0] = temp[2] * axis[0] + s * axis[1];
    R[2][1] = temp[2] * axis[1] - s * axis[0];
    R[2][2] = c + temp[2] * axis[2];
    Mat4 out;
    for (int col = 0; col < 3; ++col)
        for (int r = 0; r < 4; ++r) {
            float x = m[r] * R[col][0], y = m[4 + r] * R[col][1], z = m[8 + r] * R[col][2];
            out[4 * col + r] = x + y + z;
        }
    memcpy(m, out, 12 * sizeof(float));
}

void mat4_scale(Mat4 m, const Vec3f v) {
    for (int col = 0; col < 3; ++col)
        for (int r = 0; r < 4; ++r) m[4 * col + r] *= v[col];
}

void model_matrix(Mat4 out, const double position[3], const double rotation_deg[3], double scale) {
    static const Vec3f X = {1, 0, 0}, Y = {0, 1, 0}, Z = {0, 0, 1};
    Vec3f p = {(float)position[0], (float)position[1], (float)position[2]};
    Vec3f s = {(float)scale, (float)scale, (float)scale};
    mat4_identity(out);
    mat4_translate(out, p);
    mat4_rotate(out, radians(rotation_deg[2]), Z);
    mat4_rotate(out, radians(rotation_deg[1]), Y);
    mat4_rotate(out, radians(rotation_deg[0]), X);
    mat4_scale(out, s);
}

void view_matrix(Mat4 out, const double position[3], const double target[3], const double up[3]) {
    Vec3f eye = {(float)position[0], (float)position[1], (float)position[2]};
    Vec3f centre = {(float)target[0], (float)target[1], (float)target[2]};
    Vec3f upf = {(float)up[0], (float)up[1], (float)up[2]};
    Vec3f f = {centre[0] - eye[0], centre[1] - eye[1], centre[2] - eye[2]}, s, u;
    normalize3(f);
    cross3(s, f, upf);
    normalize3(s);
    cross3(u, s, f);
    mat4_identity(out);
    for (int i = 0; i < 3; ++i) {
        out[4 * i + 0] = s[i];
        out[4 * i + 1] = u[i];
        out[4 * i + 2] = -f[i];
    }
    out[12] = -dot3(s, eye);
    out[13] = -dot3(u, eye);
    out[14] = dot3(f, eye);
}

void projection_matrix(Mat4 out, double fov_deg, double aspect, double near, double far) {
    float fovy = (float)radians(fov_deg), a = (float)aspect, n = (float)near, f = (float)far;
    float tan_half = tanf(fovy / 2.0f);
    memset(out, 0, sizeof(Mat4));
    out[0] = 1.0f / (a * tan_half);
    out[5] = 1.0f / tan_half;
    out[10] = -(f + n) / (f - n);
    out[11] = -1.0f;
    out[14] = -(2.0f * f * n) / (f - n);
}

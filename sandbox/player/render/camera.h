/* Matrices as PyGLM makes them (mirrors sandbox/render/camera.py): float32, column-major
 * (m[4 * column + row]), each step in the order glm does it, so the numbers agree. */
#ifndef RENDER_CAMERA_H
#define RENDER_CAMERA_H

typedef float Mat4[16];
typedef float Vec3f[3];

void vec3f_normalize(Vec3f out, const double v[3]); /* glm.normalize(glm.vec3(*v)) */
void mat4_identity(Mat4 m);
void mat4_translate(Mat4 m, const Vec3f v);                 /* m = glm.translate(m, v) */
void mat4_rotate(Mat4 m, double angle_rad, const Vec3f axis); /* m = glm.rotate(m, a, axis) */
void mat4_scale(Mat4 m, const Vec3f v);                     /* m = glm.scale(m, v) */

/* model_matrix(position, rotation_deg, scale): T · Rz · Ry · Rx · S. */
void model_matrix(Mat4 out, const double position[3], const double rotation_deg[3], double scale);
void view_matrix(Mat4 out, const double position[3], const double target[3], const double up[3]);
void projection_matrix(Mat4 out, double fov_deg, double aspect, double near, double far);
double radians(double degrees); /* glm.radians of a Python float: double */
#endif

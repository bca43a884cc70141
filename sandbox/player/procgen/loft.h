/* Lofting a cross-section along y through stations, as flat triangles (mirrors
 * sandbox/procgen/loft.py). */
#ifndef PROCGEN_LOFT_H
#define PROCGEN_LOFT_H

/* A piece of a superellipse cross-section around (centre_x, centre_z) between two angles,
 * in `steps` steps; exponent 1 an ellipse, 2 a diamond, below 1 a rounded box. */
typedef struct {
    double centre_x, centre_z;
    double start, end;
    int steps;
    double exponent;
} Section;

/* A growing soup of triangles in float64, as Python keeps them before the float32 mesh:
 * corners count * 9 (3 corners x, y, z), uvs count * 6, part count. */
typedef struct {
    double *corners;
    double *uvs;
    unsigned char *part;
    int count;
    int capacity;
} TriangleList;

/* Sweep `section` through `count` stations (y, rx, rz), appending the triangles to *out with
 * part id `part`. Only the first and last station may be a tip (both radii 0). 0 on success,
 * non-zero (with a message on stderr) on a tip in the middle or out of memory. */
int loft(const double *y, const double *rx, const double *rz, int count, const Section *section,
         unsigned char part, TriangleList *out);
void triangle_list_free(TriangleList *list);
#endif

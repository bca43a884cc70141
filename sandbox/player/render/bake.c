/* Bake passes: a fullscreen quad per pass into its texture; @level by histogram. */
#include "render/bake.h"

#include "render/constants.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "data/render.h"
#include "gl/programs.h"
#include "gl/textures.h"
#include "data/params.h"


static BakeTarget targets[MAX_PASSES];
static GLuint programs[MAX_PASSES];
static GLuint quads[MAX_PASSES];
static BakeTarget measure;

/* The measured field flattened as numpy flattens it: first row at the top (v = 1). */
typedef struct {
    float value;
    int index;
} Sample;

static int by_value_then_index(const void *a, const void *b) {
    const Sample *x = a, *y = b;
    if (x->value != y->value) return x->value < y->value ? -1 : 1;
    return (x->index > y->index) - (x->index < y->index); /* numpy's stable argsort */
}

/* np.interp(x, xp, fp) for increasing xp. */
static double interp(double x, const double *xp, const Sample *fp, int n) {
    if (x > xp[n - 1]) return fp[n - 1].value;
    if (x < xp[0]) return fp[0].value;
    int lo = 0, hi = n - 1; /* xp[lo] <= x < xp[hi] unless x == xp[n - 1] */
    if (x >= xp[hi]) return fp[hi].value;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (xp[mid] <= x) lo = mid;
        else hi = mid;
    }
    if (xp[lo] == x) return fp[lo].value;
    double y0 = fp[lo].value, y1 = fp[lo + 1].value;
    double slope = (y1 - y0) / (xp[lo + 1] - xp[lo]);
    double y = slope * (x - xp[lo]) + y0;
    if (isnan(y)) {
        y = slope * (x - xp[lo + 1]) + y1;
        if (isnan(y) && y0 == y1) y = y0;
    }
    return y;
}

/* bake.py _distribution + the quantile of _levels: the value above which `share` of the
 * sphere's area lies, rows weighted by cos(latitude). */
static double level_of(const float *field, int width, int height, double share) {
    int n = width * height;
    Sample *samples = malloc(sizeof *samples * (size_t)n);
    double *cumulative = malloc(sizeof *cumulative * (size_t)n);
    double *weights = malloc(sizeof *weights * (size_t)height);
    if (!samples || !cumulative || !weights) {
        fputs("intro: out of memory measuring a bake level\n", stderr);
        exit(1);
    }
    for (int row = 0; row < height; ++row) {
        weights[row] = cos((0.5 - (row + 0.5) / height) * M_PI);
        const float *gl_row = field + (size_t)(height - 1 - row) * width; /* GL: bottom up */
        for (int x = 0; x < width; ++x) samples[row * width + x] = (Sample){gl_row[x], row * width + x};
    }
    qsort(samples, (size_t)n, sizeof *samples, by_value_then_index);
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
        double w = weights[samples[i].index / width];
        sum += w;
        cumulative[i] = sum - 0.5 * w; /* midpoints: half of a texel below its value */
    }
    for (int i = 0; i < n; ++i) cumulative[i] /= sum;
    double level = interp(1.0 - share, cumulative, samples, n);
    free(samples);
    free(cumulative);
    free(weights);
    return level;
}

/* bake.py _unpack_field: what `level_field` (shaders/lib/level.glsl) wrote, in float32 as
 * numpy computes it, field = (round(255 red) + green) / 255, rows as GL stores them. */
static float *read_field(const BakeTarget *target) {
    size_t n = (size_t)target->width * (size_t)target->height;
    float *rgba = malloc(sizeof *rgba * 4 * n), *field = malloc(sizeof *field * n);
    unsigned char *bytes = malloc(4 * n);
    if (!rgba || !field || !bytes) {
        fputs("intro: out of memory measuring a bake level\n", stderr);
        exit(1);
    }
    glBindTexture(GL_TEXTURE_2D, target->texture);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    if (target->format == FORMAT_RGBA8) { /* BakeTarget.read_floats: bytes / 255 */
        glGetTexImage(GL_TEXTURE_2D, 0, GL_RGBA, GL_UNSIGNED_BYTE, bytes);
        for (size_t i = 0; i < 4 * n; ++i) rgba[i] = (float)bytes[i] / 255.0f;
    } else {
        glGetTexImage(GL_TEXTURE_2D, 0, GL_RGBA, GL_FLOAT, rgba);
    }
    for (size_t i = 0; i < n; ++i)
        field[i] = (rintf(rgba[4 * i] * 255.0f) + rgba[4 * i + 1]) / 255.0f; /* half to even */
    free(rgba);
    free(bytes);
    return field;
}

/* The uniforms _bake sets before drawing: size, parameters, samplers. */
static void pass_uniforms(const BakePass *pass, GLuint program, int width, int height) {
    uniform_2f(program, "u_resolution", width, height);
    uniform_params(program, pass->uniforms);
    for (int unit = 0; unit < pass->input_count; ++unit)
        uniform_1i(program, pass->input_samplers[unit], unit);
}

static int bake_pass(int index) {
    const BakePass *pass = &bake_passes[index];
    int width = (int)intro_params[pass->resolution].v[0];
    double aspect = (double)pass->height / pass->width;
    int height = (int)nearbyint(width * aspect); /* Python's round: half to even */
    if (height < 1) height = 1;
    if (target_ensure(&targets[index], width, height, pass->format)) {
        fprintf(stderr, "intro: bake target %s (%dx%d) is not complete\n", pass->name, width,
                height);
        return 1;
    }
    GLuint program = programs[index] = program_build(pass->name, bake_vertex, pass->fragment);
    if (!program) return 1;
    quads[index] = fullscreen_quad(glGetAttribLocation(program, "in_position"));
    GLuint inputs[MAX_INPUTS];
    if (pass->input_count > MAX_INPUTS) {
        fprintf(stderr, "intro: bake pass %s samples more than %d passes\n", pass->name,
                MAX_INPUTS);
        return 1;
    }
    for (int i = 0; i < pass->input_count; ++i)
        inputs[i] = targets[pass->input_passes[i]].texture;
    glUseProgram(program);
    pass_uniforms(pass, program, width, height);
    if (pass->level_count) {
        const RenderConstants *k = &render_constants;
        /* in the pass's own format: llvmpipe compiles a program again per target format */
        if (target_ensure(&measure, k->measure_width, k->measure_height, pass->format)) {
            fputs("intro: the @level measuring target is not complete\n", stderr);
            return 1;
        }
        pass_uniforms(pass, program, k->measure_width, k->measure_height);
        uniform_1i(program, k->measure_uniform, 1);
        target_render(&measure, quads[index], inputs, pass->input_count);
        float *field = read_field(&measure);
        for (int i = 0; i < pass->level_count; ++i) {
            double share = intro_params[pass->level_params[i]].v[0];
            double level = level_of(field, k->measure_width, k->measure_height, share);
            uniform_1f(program, pass->level_uniforms[i], level);
        }
        free(field);
        uniform_1i(program, k->measure_uniform, 0);
        pass_uniforms(pass, program, width, height);
    }
    target_render(&targets[index], quads[index], inputs, pass->input_count);
    return 0;
}

int bake_all(void) {
    if (bake_pass_count > MAX_PASSES) {
        fputs("intro: too many bake passes\n", stderr);
        return 1;
    }
    for (int i = 0; i < bake_pass_count; ++i)
        if (bake_pass(i)) return 1;
    return 0;
}

GLuint bake_texture(const char *name) {
    for (int i = 0; i < bake_pass_count; ++i)
        if (!strcmp(bake_passes[i].name, name)) return targets[i].texture;
    return 0;
}

void bake_free(void) {
    for (int i = 0; i < bake_pass_count && i < MAX_PASSES; ++i) {
        target_release(&targets[i]);
        glDeleteProgram(programs[i]);
        glDeleteVertexArrays(1, &quads[i]);
        programs[i] = quads[i] = 0;
    }
    target_release(&measure);
    fullscreen_quad_free();
}

/* The render part of the generated data (sandbox/release/data_render.py): every GL program's
 * shaders, expanded (includes inlined, defines applied) and minified as the sandbox compiles
 * them, the bake passes in bake order, and which parameter drives which uniform. */
#ifndef DATA_RENDER_H
#define DATA_RENDER_H

/* How a parameter's components reach its uniform: glUniform1f, 1i, 2f, 3f or 4f. */
typedef enum { UNIFORM_FLOAT, UNIFORM_INT, UNIFORM_VEC2, UNIFORM_VEC3, UNIFORM_VEC4 } UniformType;

/* A parameter with a uniform: its value goes to `uniform` as `type`. */
typedef struct {
    const char *uniform;
    int param; /* its place in intro_params[] (data/params.h): no ids in the release */
    UniformType type;
} ParamUniform;

typedef struct {
    const ParamUniform *items;
    int count;
} ParamUniforms;

/* An object program (`programs.add(name, ...)` in sandbox/render/) and its `@param` uniforms
 * (sandbox/render/program_params.py), set once when it is built: nothing else writes them. */
typedef struct {
    const char *name; /* "planet", "clouds", "atmosphere", "sky", "sun", "ship", ... */
    const char *vertex;
    const char *fragment;
    ParamUniforms params;
    int caster; /* the index of NAME:caster, its shadow-map program, or -1 */
} ProgramSource;

extern const ProgramSource render_programs[];
extern const int render_program_count;

typedef enum { FORMAT_RGBA8, FORMAT_RGBA16F, FORMAT_RGBA32F } TextureFormat;

/* One bake pass (sandbox/render/bake.py): fragment shader over bake_vertex, into a texture of the
 * pass's `<name>.resolution` width and the @texture aspect. */
typedef struct {
    const char *name;
    const char *fragment;
    int width, height; /* the @texture size: the height follows the width at this aspect */
    int resolution;    /* its PASS.resolution parameter's place in intro_params[] */
    TextureFormat format;
    ParamUniforms uniforms;
    /* @input samplers sorted by uniform name (texture unit = position), each naming the
     * index in bake_passes of the pass it samples. */
    const char *const *input_samplers;
    const int *input_passes;
    int input_count;
    /* @level uniforms and the share parameter each one follows (sorted by uniform name). */
    const char *const *level_uniforms;
    const int *level_params; /* places in intro_params[] */
    int level_count;
} BakePass;

extern const char bake_vertex[];
extern const BakePass bake_passes[]; /* inputs before the passes that read them */
extern const int bake_pass_count;

/* Planet materials (sandbox/render/planets.py MATERIALS, in order: the first is the
 * fallback) and the uniforms of each; the ships' uniforms (sandbox/render/fleets.py). */
typedef struct {
    int atmosphere; /* its MATERIAL.atmosphere parameter's place in intro_params[] */
    ParamUniforms uniforms;
} Material;

extern const Material planet_materials[];
extern const int planet_material_count;


/* The tempo map of the music, for the shaders' u_beat and u_bar (render/music.c mirrors
 * sandbox/audio/music_clock.py): tempo rows and meter rows as TempoMap.tables gives them. */
typedef struct {
    double tick, seconds, seconds_per_tick;
} TempoRow;

typedef struct {
    double tick, bar, ticks_per_beat, beats_per_bar;
} MeterRow;

extern const TempoRow music_tempo[];
extern const int music_tempo_count; /* 0: no music */
extern const MeterRow music_meter[];
extern const int music_meter_count;
extern const double music_ticks_per_beat;

/* Constants of the Python renderer, so the player cannot drift from them. */
typedef struct {
    double near, far, sun_distance;           /* render/frame.py */
    double atmosphere_shell, atmosphere_depth; /* render/planets.py */
    int planet_stacks, planet_slices;          /* render/planets.py STACKS, SLICES */
    int measure_width, measure_height;         /* bake.py MEASURE_SIZE */
    const char *measure_uniform;               /* bake.py MEASURE_UNIFORM */
    int samples;                               /* gl/offscreen.py DEFAULT_SAMPLES */
} RenderConstants;

extern const RenderConstants render_constants;
#endif

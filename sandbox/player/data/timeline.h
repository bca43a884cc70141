/* The timeline part of the generated data (sandbox/release/data_timeline.py): sandbox.release.snapshot's
 * scenes, their objects, the camera/sun values scene files set, and the events. Names are
 * written as enum constants (ACTION_MOVE_TO, EASING_IN_QUAD, FORMATION_RING, CHANNEL_FOV,
 * CURVE_BEZIER, OBJECT_FLEET), so a name the C code does not know fails to compile.
 * Numbers are doubles written to round-trip, so C starts from Python's exact float64 values. */
#ifndef DATA_TIMELINE_H
#define DATA_TIMELINE_H
#include "timeline/actions.h"
#include "timeline/easing.h"
#include "timeline/state.h"

/* An event's or set's target when it is not one of timeline_objects. */
enum { TARGET_CAMERA = -1, TARGET_SUN = -2, TARGET_MUSIC = -3 };

/* A scene's name and an object's id, read only by `--state` (a test face): the release writes
 * them through FACE_NAME, so the shipped build (no INTRO_FACES) carries none. */
#ifdef INTRO_FACES
#define FACE_NAME(...) , __VA_ARGS__
#else
#define FACE_NAME(...)
#endif

typedef struct {
    double start, end;
    int first_object, object_count; /* into timeline_objects: planets, fleets, skydomes */
#ifdef INTRO_FACES
    const char *name;
#endif
} TimelineScene;

/* An object at its scene's start: channel values (defaults filled in) and its kind's
 * properties (timeline/kinds.h; the release writes each row with designated initializers). */
typedef struct {
#ifdef INTRO_FACES
    const char *id;
#endif
    ObjectType type;
    double position[3], rotation[3], scale, opacity;
    FormationKind formation;
    double spacing, formation_radius;
    int lift_planet; /* the planet's index among its scene's objects, or -1: flying */
    double lift_progress, lift_stagger;
    int material; /* planet: its index in planet_materials (render.planets.material_for) */
    ObjectProps props;
} TimelineObject;

/* A camera or sun channel's value: what a scene file sets at its start (timeline_sets) or the
 * channel's value before anything sets it (timeline_defaults; scene -1). */
typedef struct {
    int scene;
    int target; /* TARGET_CAMERA or TARGET_SUN */
    ChannelId channel;
    double value[3];
} TimelineSet;

typedef struct {
    double start, end; /* absolute seconds */
    int scene;
    int target; /* index into timeline_objects, or TARGET_* */
    ChannelId channel;
    Action action;
    Easing easing;
    int option;                   /* FormationKind (formation), PathCurve (follow_path), or 0 */
    int first_param, param_count; /* into timeline_params, defaults filled in */
} TimelineEvent;

/* A key of an animated parameter (sandbox/timeline/keys.py), sorted by parameter, then time:
 * `param` is its place in intro_params[], its `count` numbers start at timeline_params[first],
 * `easing` is the curve on to the next key of the parameter, or KEY_STEP (hold). */
enum { KEY_STEP = -1 };
typedef struct {
    double time; /* absolute seconds */
    int param, easing, first, count;
} TimelineKey;

extern const TimelineScene timeline_scenes[];
extern const int timeline_scene_count;
extern const TimelineObject timeline_objects[];
extern const int timeline_object_count;
extern const TimelineSet timeline_sets[];
extern const int timeline_set_count;
extern const TimelineSet timeline_defaults[];
extern const int timeline_default_count;
extern const TimelineEvent timeline_events[]; /* in play order (ExportData: by start, stable) */
extern const int timeline_event_count;
extern const TimelineKey timeline_keys[];
extern const int timeline_key_count;
extern const double timeline_params[];
extern const int timeline_seeds[];
#endif

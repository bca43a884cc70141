/* What the world looks like at one instant (mirrors sandbox/timeline/state.py).
 * timeline/calendar.c fills a WorldState for any t; the renderer reads it and never writes it.
 * Angles are Euler degrees about x, then y, then z; all numbers are doubles, as in Python. */
#ifndef TIMELINE_STATE_H
#define TIMELINE_STATE_H

#include "timeline/kinds.h"

#define MAX_OBJECTS 64

typedef enum { FORMATION_GRID, FORMATION_V, FORMATION_RING, FORMATION_SPHERE, FORMATION_SCATTER } FormationKind;

/* A fleet's formation, possibly mid-way from `previous` to this one (blend < 1).
 * `previous` points into the calendar's own storage and stays valid while it is loaded. */
typedef struct FormationState {
    FormationKind kind;
    double spacing;
    double radius; /* 0: derived from spacing */
    double blend;
    const struct FormationState *previous;
} FormationState;

typedef struct {
    int planet; /* index into WorldState.objects of the planet it lifts off, or -1: flying */
    double progress;
    double stagger;
} LiftState;

/* A fleet's missiles (state.py LaunchState): progress 0 not launched .. 1 arrived. */
typedef struct {
    double progress;
    double target[3];
    double arc;
} LaunchState;

/* The names (a scene's, an object's id) are read only by `--state` (a test face): the shipped
 * build, without INTRO_FACES, carries none of them. */
typedef struct {
    int index;
#ifdef INTRO_FACES
    const char *name;
#endif
    double start, end;
} SceneRef;

typedef struct {
    double position[3], target[3], up[3];
    double fov; /* vertical, degrees */
} CameraState;

typedef struct {
    double direction[3]; /* unit vector from the origin towards the sun */
    double distance, size, opacity;
} SunState;

/* An object of the playing scene: its channels' values at t and its kind's static properties
 * (OBJECT_PROPS of timeline/kinds.h, generated from sandbox/timeline/kinds/: texture, radius, count,
 * seed, program, mesh, ... each kind fills its own). */
typedef struct ObjectState {
#ifdef INTRO_FACES
    const char *id;
#endif
    ObjectType type;
    double position[3], rotation[3];
    double scale, opacity;
    int visible;
    double explosion; /* planet: 0 intact .. 1: its explosion is over */
    FormationState formation; /* fleet */
    LiftState lift;
    LaunchState launch;
    double time;
    int material; /* planet: its index in planet_materials */
    const int *seeds; /* fleet: ship i uses seeds[i % seed_count] (into timeline_seeds) */
    OBJECT_PROPS
} ObjectState;

typedef struct {
    double time;
    SceneRef scene;
    CameraState camera;
    SunState sun;
    int music_started; /* 0 until the music starts */
    double music_start;
    int object_count;
    ObjectState objects[MAX_OBJECTS]; /* the playing scene's objects, in scene-file order */
} WorldState;

#endif

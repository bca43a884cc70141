/* The actions events perform (mirrors sandbox/timeline/actions.py): each writes one channel
 * from the channel's value at the event's start, the event's numbers and the eased progress.
 * Enum constants are ACTION_ / CHANNEL_ / CURVE_ + the Python name upper-cased. */
#ifndef TIMELINE_ACTIONS_H
#define TIMELINE_ACTIONS_H
#include "timeline/state.h"

typedef enum {
    ACTION_MOVE_TO,
    ACTION_ROTATE_TO,
    ACTION_SCALE_TO,
    ACTION_FADE,
    ACTION_ORBIT,
    ACTION_FOLLOW_PATH,
    ACTION_LOOK_AT,
    ACTION_UP_TO,
    ACTION_FOV_TO,
    ACTION_FORMATION,
    ACTION_LIFT_OFF,
    ACTION_LAUNCH,
    ACTION_EXPLODE,
    ACTION_START_MUSIC
} Action;

/* The animatable channels (sandbox/timeline/model.py TYPE_CHANNELS). */
typedef enum {
    CHANNEL_POSITION,
    CHANNEL_ROTATION,
    CHANNEL_SCALE,
    CHANNEL_OPACITY,
    CHANNEL_FORMATION,
    CHANNEL_LIFT,
    CHANNEL_TARGET,
    CHANNEL_UP,
    CHANNEL_FOV,
    CHANNEL_START,
    CHANNEL_LAUNCH,
    CHANNEL_EXPLOSION,
    CHANNEL_COUNT
} ChannelId;

/* follow_path's `curve` option. */
typedef enum { CURVE_CATMULL_ROM, CURVE_BEZIER } PathCurve;

/* One channel's value: v[0..2] for vectors, v[0] for numbers (an explosion's progress too)
 * and the music's start time (`present` 0: None, the music has not started), or a formation,
 * a lift or a launch. */
typedef struct {
    double v[3];
    int present;
    FormationState formation;
    LiftState lift;
    LaunchState launch;
} ChannelValue;

/* What an event needs to apply its action (a view of the generated TimelineEvent). */
typedef struct {
    Action action;
    int option; /* FormationKind for formation, PathCurve for follow_path */
    double start;
    const double *params; /* with the schema's defaults filled in */
    int param_count;
} ActionCall;

/* The channel's value with eased progress e, from `start` (which must outlive the result: a
 * formation's blend chain points at start->formation). */
ChannelValue action_apply(const ActionCall *call, const ChannelValue *start, double e);
#endif

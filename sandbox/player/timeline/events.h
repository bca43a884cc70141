/* Channels (mirrors sandbox/timeline/events.py): one animated value of one target, evaluated
 * at any t with a bisect and one action call. Segments are sorted by start once (stably: among
 * equal starts the last one wins) and the value at each segment's start is precomputed. */
#ifndef TIMELINE_EVENTS_H
#define TIMELINE_EVENTS_H
#include "timeline/actions.h"
#include "timeline/easing.h"

/* An event bound to its action (call.action) and curve, or (set != NULL) a value a scene file
 * gives a carried-over channel at the scene's start. */
typedef struct {
    double start, end;
    ActionCall call;
    Easing easing;
    const double *set; /* a set segment's value (3 numbers), or NULL for an event */
} Segment;

typedef struct {
    ChannelValue initial;
    int count;
    Segment *segments;         /* sorted by start */
    ChannelValue *start_values; /* the channel's value at each segment's start */
} Channel;

/* Sort `segments` in place and precompute the start values into `start_values[count]`; both
 * arrays belong to the caller and must outlive the channel (formation chains point in). */
void channel_init(Channel *channel, ChannelValue initial, Segment *segments, int count,
                  ChannelValue *start_values);
ChannelValue channel_value(const Channel *channel, double t);
#endif

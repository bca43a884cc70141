/* The event calendar (mirrors sandbox/timeline/calendar.py): the release's scenes, objects
 * and events (data/timeline.h), evaluated at any t as a pure function of t. */
#ifndef TIMELINE_CALENDAR_H
#define TIMELINE_CALENDAR_H
#include <stdio.h>

#include "timeline/state.h"

void calendar_init(void);                       /* build channels once; before any evaluate */
void calendar_evaluate(double t, WorldState *world); /* and the animated parameters at t */
double calendar_start(void);
double calendar_end(void);

#ifdef INTRO_FACES
/* `intro --state T`: camera, sun, music and every object's state (with each ship's model
 * matrix) as text that tests/player parse. */
void state_write(const WorldState *world, FILE *out);
#endif
#endif

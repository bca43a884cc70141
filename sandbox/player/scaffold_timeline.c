/* SCAFFOLDING (delete when timeline_*.c exist): placeholders so the player links meanwhile. */
#include <stdio.h>
#include <string.h>
#include "timeline_calendar.h"
void calendar_init(void) {}
void calendar_evaluate(double t, WorldState *world) { memset(world, 0, sizeof *world); world->time = t; }
double calendar_start(void) { return 0.0; }
double calendar_end(void) { return 0.0; }
void state_write(const WorldState *world, FILE *out) { (void)world; fputs("timeline not built yet\n", out); }
#include "timeline_formations.h"
void fleet_instance_matrices(const ObjectState *fleet, const WorldState *world, float *out) { (void)world; memset(out, 0, sizeof(float) * 16 * (size_t)fleet->count); }

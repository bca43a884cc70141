/* The event calendar (mirrors sandbox/timeline/calendar.py): every object's channels and the
 * carried-over camera, sun and music channels, built once from data/timeline.h; evaluate is a
 * pure function of t (one bisect and at most one action per channel of the playing scene). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "data/render.h"
#include "data/timeline.h"
#include "timeline/calendar.h"
#include "timeline/events.h"
#include "timeline/formations.h"
#include "timeline/keys.h"

enum { GLOBAL_COUNT = 3 }; /* camera, sun, music: channel owners after the objects */

static Channel *channels; /* (object_count + GLOBAL_COUNT) * CHANNEL_COUNT */
static Segment *segments;
static ChannelValue *start_values;

static const char *const FORMATION_NAMES[] = {
    [FORMATION_GRID] = "grid", [FORMATION_V] = "v", [FORMATION_RING] = "ring",
    [FORMATION_SPHERE] = "sphere", [FORMATION_SCATTER] = "scatter"};

/* Objects own channels 0.., then camera, sun and music (target -1, -2, -3). */
static int owner(int target) { return target >= 0 ? target : timeline_object_count - 1 - target; }

static Channel *channel_of(int target, ChannelId channel) {
    return &channels[owner(target) * CHANNEL_COUNT + channel];
}

static void *allocate(size_t count, size_t size) {
    void *p = calloc(count ? count : 1, size);
    if (!p) {
        fputs("intro: out of memory\n", stderr);
        exit(1);
    }
    return p;
}

static ChannelValue object_initial(const TimelineObject *o, ChannelId channel) {
    ChannelValue v = {0};
    const double *from = channel == CHANNEL_POSITION ? o->position
                         : channel == CHANNEL_ROTATION ? o->rotation
                                                       : NULL;
    for (int k = 0; from && k < 3; ++k) v.v[k] = from[k];
    if (channel == CHANNEL_SCALE) v.v[0] = o->scale;
    if (channel == CHANNEL_OPACITY) v.v[0] = o->opacity;
    v.formation = (FormationState){o->formation, o->spacing, o->formation_radius, 1.0, NULL};
    v.lift = (LiftState){o->lift_planet, o->lift_progress, o->lift_stagger};
    return v; /* launch and explosion start at zero: CHANNEL_DEFAULTS, no scene file sets them */
}

static ChannelValue global_initial(int target, ChannelId channel) {
    ChannelValue v = {0};
    for (int i = 0; i < timeline_default_count; ++i) {
        const TimelineSet *d = &timeline_defaults[i];
        if (d->target == target && d->channel == channel) {
            for (int k = 0; k < 3; ++k) v.v[k] = d->value[k];
            v.present = 1;
        }
    }
    return v;
}

static Segment event_segment(const TimelineEvent *e) {
    ActionCall call = {e->action, e->option, e->start, timeline_params + e->first_param,
                       e->param_count};
    Segment s = {e->start, e->end, call, e->easing, NULL};
    return s;
}

static Segment set_segment(const TimelineSet *set) {
    Segment s = {timeline_scenes[set->scene].start, timeline_scenes[set->scene].start,
                 {ACTION_MOVE_TO, 0, 0.0, NULL, 0}, EASING_LINEAR, set->value};
    return s;
}

/* Segments in the order Python appends them (per scene: the file's sets, then its events), so
 * that the stable sort breaks ties among equal starts the same way. */
static int gather(int target, ChannelId channel, Segment *out) {
    int n = 0;
    for (int s = 0; s < timeline_scene_count; ++s) {
        for (int i = 0; i < timeline_set_count; ++i) {
            const TimelineSet *set = &timeline_sets[i];
            if (set->scene == s && set->target == target && set->channel == channel) {
                if (out) out[n] = set_segment(set);
                ++n;
            }
        }
        for (int i = 0; i < timeline_event_count; ++i) {
            const TimelineEvent *e = &timeline_events[i];
            if (e->scene == s && e->target == target && e->channel == channel) {
                if (out) out[n] = event_segment(e);
                ++n;
            }
        }
    }
    return n;
}

void calendar_init(void) {
    int owners = timeline_object_count + GLOBAL_COUNT;
    int total = timeline_event_count + timeline_set_count;
    channels = allocate((size_t)owners * CHANNEL_COUNT, sizeof *channels);
    segments = allocate((size_t)total, sizeof *segments);
    start_values = allocate((size_t)total, sizeof *start_values);
    int used = 0;
    for (int o = 0; o < owners; ++o) {
        int target = o < timeline_object_count ? o : timeline_object_count - 1 - o;
        for (int c = 0; c < CHANNEL_COUNT; ++c) {
            int n = gather(target, (ChannelId)c, segments + used);
            ChannelValue initial = target >= 0
                                       ? object_initial(&timeline_objects[target], (ChannelId)c)
                                       : global_initial(target, (ChannelId)c);
            channel_init(channel_of(target, (ChannelId)c), initial, segments + used, n,
                         start_values + used);
            used += n;
        }
    }
}

double calendar_start(void) { return timeline_scenes[0].start; }
double calendar_end(void) { return timeline_scenes[timeline_scene_count - 1].end; }

/* The scene playing at t: the last one started (the first before the intro starts). */
static int scene_index(double t) {
    int i = 0;
    while (i + 1 < timeline_scene_count && timeline_scenes[i + 1].start <= t) ++i;
    return i;
}

static void copy3(double *to, const double *from) {
    for (int k = 0; k < 3; ++k) to[k] = from[k];
}

static ObjectState object_state(int index, const TimelineScene *scene, double t) {
    const TimelineObject *o = &timeline_objects[index];
    ChannelValue position = channel_value(channel_of(index, CHANNEL_POSITION), t);
    ChannelValue rotation = channel_value(channel_of(index, CHANNEL_ROTATION), t);
    ObjectState s = {0};
#ifdef INTRO_FACES
    s.id = o->id;
#endif
    s.type = o->type;
    copy3(s.position, position.v);
    copy3(s.rotation, rotation.v);
    s.scale = channel_value(channel_of(index, CHANNEL_SCALE), t).v[0];
    s.opacity = channel_value(channel_of(index, CHANNEL_OPACITY), t).v[0];
    s.visible = s.opacity > 0.0;
    object_props_copy(&s, &o->props);
    s.material = o->material;
    s.seeds = timeline_seeds + o->props.first_seed;
    s.time = t;
    s.explosion = channel_value(channel_of(index, CHANNEL_EXPLOSION), t).v[0];
    s.formation = channel_value(channel_of(index, CHANNEL_FORMATION), t).formation;
    s.lift = channel_value(channel_of(index, CHANNEL_LIFT), t).lift;
    s.launch = channel_value(channel_of(index, CHANNEL_LAUNCH), t).launch;
    /* Spin turns about the planet's own y axis: tilt goes in rotation z (applied after y). */
    if (o->type == OBJECT_PLANET) s.rotation[1] = s.rotation[1] + o->props.spin * (t - scene->start);
    return s;
}

void calendar_evaluate(double t, WorldState *world) {
    keys_apply(t); /* the parameters at t too: everything drawn after this reads them */
    int index = scene_index(t);
    const TimelineScene *scene = &timeline_scenes[index];
    world->time = t;
    world->scene.index = index;
#ifdef INTRO_FACES
    world->scene.name = scene->name;
#endif
    world->scene.start = scene->start;
    world->scene.end = scene->end;
    CameraState *camera = &world->camera;
    copy3(camera->position, channel_value(channel_of(TARGET_CAMERA, CHANNEL_POSITION), t).v);
    copy3(camera->target, channel_value(channel_of(TARGET_CAMERA, CHANNEL_TARGET), t).v);
    copy3(camera->up, channel_value(channel_of(TARGET_CAMERA, CHANNEL_UP), t).v);
    camera->fov = channel_value(channel_of(TARGET_CAMERA, CHANNEL_FOV), t).v[0];
    const double *sun = channel_value(channel_of(TARGET_SUN, CHANNEL_POSITION), t).v;
    double sx = sun[0], sy = sun[1], sz = sun[2];
    double distance = sqrt(sx * sx + sy * sy + sz * sz);
    world->sun.distance = distance;
    world->sun.direction[0] = distance ? sx / distance : 0.0;
    world->sun.direction[1] = distance ? sy / distance : 0.0;
    world->sun.direction[2] = distance ? sz / distance : 1.0;
    world->sun.size = channel_value(channel_of(TARGET_SUN, CHANNEL_SCALE), t).v[0];
    world->sun.opacity = channel_value(channel_of(TARGET_SUN, CHANNEL_OPACITY), t).v[0];
    ChannelValue music = channel_value(channel_of(TARGET_MUSIC, CHANNEL_START), t);
    world->music_started = music.present;
    world->music_start = music.present ? music.v[0] : 0.0;
    world->object_count = scene->object_count < MAX_OBJECTS ? scene->object_count : MAX_OBJECTS;
    for (int i = 0; i < world->object_count; ++i)
        world->objects[i] = object_state(scene->first_object + i, scene, t);
}

#ifdef INTRO_FACES
static void write3(FILE *out, const char *owner, const char *field, const double *v) {
    fprintf(out, "%s.%s %.17g %.17g %.17g\n", owner, field, v[0], v[1], v[2]);
}

/* The kind's static properties, as sandbox/timeline/kinds/ declares them (timeline/kinds.c). */
static void write_props(const ObjectState *o, FILE *out) {
    for (int i = 0; i < object_prop_field_count; ++i) {
        const PropField *p = &object_prop_fields[i];
        if (p->kind != o->type) continue;
        const char *at = (const char *)o + p->offset;
        const int *ints = (const int *)at;
        fprintf(out, "%s.%s", o->id, p->name);
        switch (p->type) {
        case PROP_DOUBLE: fprintf(out, " %.17g", *(const double *)at); break;
        case PROP_INT: fprintf(out, " %d", *ints); break;
        case PROP_STRING: fprintf(out, " %s", *(const char *const *)at); break;
        case PROP_ENUM: fprintf(out, " %s", p->choices[*ints]); break;
        case PROP_PROGRAM: fprintf(out, " %s", render_programs[*ints].name); break;
        case PROP_SEEDS:
            for (int k = 0; k < o->seed_count; ++k) fprintf(out, " %d", o->seeds[k]);
            break;
        case PROP_TEXTURES:
            for (int k = 0; k < p->size && ints[k] != TEXTURE_NONE; ++k)
                fprintf(out, " %s", ints[k] == TEXTURE_SCENE ? "scene" : bake_passes[ints[k]].name);
            break;
        }
        fputc('\n', out);
    }
}

static void write_fleet(const ObjectState *o, const WorldState *world, FILE *out) {
    fprintf(out, "%s.formation", o->id);
    for (const FormationState *f = &o->formation; f; f = f->previous)
        fprintf(out, " %s %.17g %.17g %.17g", FORMATION_NAMES[f->kind], f->spacing, f->radius,
                f->blend);
    const char *planet = o->lift.planet >= 0 ? world->objects[o->lift.planet].id : "none";
    fprintf(out, "\n%s.lift %s %.17g %.17g\n", o->id, planet, o->lift.progress, o->lift.stagger);
    fprintf(out, "%s.time %.17g\n", o->id, o->time);
    const LaunchState *l = &o->launch;
    fprintf(out, "%s.launch %.17g %.17g %.17g %.17g %.17g\n", o->id, l->progress, l->target[0],
            l->target[1], l->target[2], l->arc);
    float *m = allocate((size_t)o->count * 16, sizeof *m);
    fleet_instance_matrices(o, world, m);
    for (int i = 0; i < o->count; ++i) {
        fprintf(out, "%s.ship.%d", o->id, i);
        for (int k = 0; k < 16; ++k) fprintf(out, " %.9g", (double)m[16 * i + k]);
        fputc('\n', out);
    }
    free(m);
}

void state_write(const WorldState *world, FILE *out) {
    fprintf(out, "time %.17g\n", world->time);
    fprintf(out, "scene %d %s %.17g %.17g\n", world->scene.index, world->scene.name,
            world->scene.start, world->scene.end);
    write3(out, "camera", "position", world->camera.position);
    write3(out, "camera", "target", world->camera.target);
    write3(out, "camera", "up", world->camera.up);
    fprintf(out, "camera.fov %.17g\n", world->camera.fov);
    write3(out, "sun", "direction", world->sun.direction);
    fprintf(out, "sun.distance %.17g\nsun.size %.17g\nsun.opacity %.17g\n", world->sun.distance,
            world->sun.size, world->sun.opacity);
    if (world->music_started)
        fprintf(out, "music.start %.17g\n", world->music_start);
    else
        fputs("music.start none\n", out);
    for (int i = 0; i < world->object_count; ++i) {
        const ObjectState *o = &world->objects[i];
        fprintf(out, "object.%s %s\n", o->id, object_type_names[o->type]);
        write3(out, o->id, "position", o->position);
        write3(out, o->id, "rotation", o->rotation);
        fprintf(out, "%s.scale %.17g\n%s.opacity %.17g\n%s.visible %d\n", o->id, o->scale, o->id,
                o->opacity, o->id, o->visible);
        write_props(o, out);
        if (o->type == OBJECT_PLANET) fprintf(out, "%s.explosion %.17g\n", o->id, o->explosion);
        if (o->type == OBJECT_FLEET) write_fleet(o, world, out);
    }
}
#endif

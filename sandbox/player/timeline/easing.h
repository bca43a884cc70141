/* Easing curves (mirrors sandbox/timeline/easing.py): progress p in [0, 1] to how far a value
 * has moved. Enum constants are EASING_ + the Python name upper-cased (the generated data
 * names them so), in any order. */
#ifndef TIMELINE_EASING_H
#define TIMELINE_EASING_H

typedef enum {
    EASING_LINEAR,
    EASING_IN_QUAD,
    EASING_OUT_QUAD,
    EASING_IN_OUT_QUAD,
    EASING_IN_CUBIC,
    EASING_OUT_CUBIC,
    EASING_IN_OUT_CUBIC,
    EASING_IN_SINE,
    EASING_OUT_SINE,
    EASING_IN_OUT_SINE,
    EASING_SMOOTHSTEP,
    EASING_SMOOTHERSTEP
} Easing;

/* The curve at p, with p clamped to [0, 1] and both ends exact (Python's `ease`). */
double ease(Easing curve, double p);
#endif

/* Keys (mirrors sandbox/timeline/keys.py, KeyTrack.value): one pass over the generated keys,
 * a parameter's keys being one run of them. */
#include "timeline/keys.h"

#include "data/data.h"

void keys_apply(double t) {
    for (int i = 0, end; i < timeline_key_count; i = end) {
        int param = timeline_keys[i].param, at = i; /* at: the last key started by t, else i */
        for (end = i + 1; end < timeline_key_count && timeline_keys[end].param == param; ++end)
            if (timeline_keys[end].time <= t) at = end;
        const TimelineKey *a = &timeline_keys[at], *b = at + 1 < end ? a + 1 : a;
        double e = 0.0;
        if (b != a && t >= a->time && a->easing != KEY_STEP)
            e = ease((Easing)a->easing, (t - a->time) / (b->time - a->time));
        for (int c = 0; c < a->count; ++c)
            intro_params[param].v[c] =
                timeline_params[a->first + c] * (1.0 - e) + timeline_params[b->first + c] * e;
    }
}

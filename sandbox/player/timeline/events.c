/* Channels (mirrors sandbox/timeline/events.py): sorted segments, start values precomputed
 * once, evaluate = bisect for the last segment started by t + one action call. */
#include "timeline/events.h"

/* Raw progress in [0, 1]: an event with no duration is complete from its start. */
static double progress(const Segment *s, double t) {
    double duration = s->end - s->start;
    if (duration <= 0.0) return t >= s->start ? 1.0 : 0.0;
    double p = (t - s->start) / duration;
    return p < 0.0 ? 0.0 : p > 1.0 ? 1.0 : p;
}

static ChannelValue segment_value(const Segment *s, const ChannelValue *start, double t) {
    if (s->set) {
        ChannelValue out = *start;
        for (int k = 0; k < 3; ++k) out.v[k] = s->set[k];
        return out;
    }
    return action_apply(&s->call, start, ease(s->easing, progress(s, t)));
}

void channel_init(Channel *channel, ChannelValue initial, Segment *segments, int count,
                  ChannelValue *start_values) {
    /* Insertion sort: stable, so segments starting together keep their order (last wins). */
    for (int i = 1; i < count; ++i) {
        Segment s = segments[i];
        int j = i;
        for (; j > 0 && segments[j - 1].start > s.start; --j) segments[j] = segments[j - 1];
        segments[j] = s;
    }
    channel->initial = initial;
    channel->count = count;
    channel->segments = segments;
    channel->start_values = start_values;
    for (int i = 0; i < count; ++i)
        start_values[i] = i == 0 ? initial
                                 : segment_value(&segments[i - 1], &start_values[i - 1],
                                                 segments[i].start);
}

ChannelValue channel_value(const Channel *channel, double t) {
    /* bisect_right(starts, t) - 1: the last segment with start <= t */
    int low = 0, high = channel->count;
    while (low < high) {
        int mid = (low + high) / 2;
        if (t < channel->segments[mid].start)
            high = mid;
        else
            low = mid + 1;
    }
    int i = low - 1;
    if (i < 0) return channel->initial;
    return segment_value(&channel->segments[i], &channel->start_values[i], t);
}

/* LZMA1 decoding, after the format's specification (Igor Pavlov's LZMA SDK description):
 * a binary range decoder with adaptive 11-bit probabilities; literals coded bit by bit in
 * the context of the previous byte's top bits (and, after a match, of the byte at the last
 * distance); matches as a length and a distance, or a repeat of one of the last four
 * distances; a 12-state machine of what came last chooses the probabilities. */
#include "lzma_decode.h"

typedef unsigned short Prob;
#define PROB_INIT 1024 /* one half, in 11 bits */

typedef struct {
    const unsigned char *in, *end;
    unsigned range, code;
} RangeDecoder;

static unsigned next_byte(RangeDecoder *rc) { return rc->in < rc->end ? *rc->in++ : 0; }

static void normalize(RangeDecoder *rc) {
    if (rc->range < 1u << 24) rc->range <<= 8, rc->code = rc->code << 8 | next_byte(rc);
}

static unsigned bit(RangeDecoder *rc, Prob *p) {
    unsigned bound = (rc->range >> 11) * *p, b;
    if (rc->code < bound)
        rc->range = bound, *p += (2048 - *p) >> 5, b = 0;
    else
        rc->range -= bound, rc->code -= bound, *p -= *p >> 5, b = 1;
    normalize(rc);
    return b;
}

/* `bits` bits, most significant first, through the tree of probabilities at `p`. */
static unsigned tree(RangeDecoder *rc, Prob *p, int bits) {
    unsigned m = 1;
    for (int i = 0; i < bits; i++) m = m << 1 | bit(rc, p + m);
    return m - (1u << bits);
}

/* `bits` bits, least significant first (distance tails). */
static unsigned reverse_tree(RangeDecoder *rc, Prob *p, int bits) {
    unsigned m = 1, value = 0;
    for (int i = 0; i < bits; i++) {
        unsigned b = bit(rc, p + m);
        m = m << 1 | b, value |= b << i;
    }
    return value;
}

/* `bits` bits of even probability. */
static unsigned direct(RangeDecoder *rc, int bits) {
    unsigned value = 0;
    for (int i = 0; i < bits; i++) {
        rc->range >>= 1;
        unsigned b = rc->code >= rc->range;
        if (b) rc->code -= rc->range;
        value = value << 1 | b;
        normalize(rc);
    }
    return value;
}

#define STATES 12
#define POS_STATES 16 /* 1 << the largest pb */

typedef struct {
    Prob choice, choice2, low[POS_STATES][8], mid[POS_STATES][8], high[256];
} LengthProbs;

typedef struct {
    Prob is_match[STATES][POS_STATES], is_rep[STATES], is_rep_g0[STATES], is_rep_g1[STATES],
        is_rep_g2[STATES], is_rep0_long[STATES][POS_STATES];
    Prob slot[4][64], special[115], align[16];
    LengthProbs length, rep_length;
    Prob literal[0x300 << LZMA_MAX_LC_LP];
} Model;

static Model model; /* zeroed .bss: no stack probe, nothing on the stub's stack */

static unsigned length(RangeDecoder *rc, LengthProbs *p, unsigned pos_state) {
    if (!bit(rc, &p->choice)) return tree(rc, p->low[pos_state], 3);
    if (!bit(rc, &p->choice2)) return 8 + tree(rc, p->mid[pos_state], 3);
    return 16 + tree(rc, p->high, 8);
}

static unsigned distance(RangeDecoder *rc, unsigned len) {
    unsigned slot = tree(rc, model.slot[len < 3 ? len : 3], 6);
    if (slot < 4) return slot;
    int bits = (int)(slot >> 1) - 1;
    unsigned dist = (2 | (slot & 1)) << bits;
    if (slot < 14) return dist + reverse_tree(rc, model.special + dist - slot, bits);
    dist += direct(rc, bits - 4) << 4;
    return dist + reverse_tree(rc, model.align, 4);
}

int lzma_decode(const unsigned char *in, size_t in_size, unsigned char *out, size_t out_size,
                int lc, int lp, int pb) {
    if (lc + lp > LZMA_MAX_LC_LP || pb > 4 || in_size < 5) return 1;
    Prob *all = (Prob *)&model;
    for (size_t i = 0; i < sizeof model / sizeof *all; i++) all[i] = PROB_INIT;
    RangeDecoder rc = {in, in + in_size, 0xFFFFFFFFu, 0};
    for (int i = 0; i < 5; i++) rc.code = rc.code << 8 | next_byte(&rc);

    unsigned state = 0, rep0 = 0, rep1 = 0, rep2 = 0, rep3 = 0;
    size_t pos = 0;
    while (pos < out_size) {
        unsigned pos_state = (unsigned)pos & ((1u << pb) - 1);
        if (!bit(&rc, &model.is_match[state][pos_state])) {
            unsigned previous = pos ? out[pos - 1] : 0;
            unsigned context = (((unsigned)pos & ((1u << lp) - 1)) << lc) + (previous >> (8 - lc));
            Prob *p = model.literal + 0x300 * context;
            unsigned symbol = 1;
            if (state >= 7) { /* after a match: the byte at rep0 steers until it differs */
                unsigned match = out[pos - rep0 - 1];
                do {
                    unsigned match_bit = (match >> 7) & 1;
                    match <<= 1;
                    unsigned b = bit(&rc, p + ((1 + match_bit) << 8) + symbol);
                    symbol = symbol << 1 | b;
                    if (b != match_bit) break;
                } while (symbol < 0x100);
            }
            while (symbol < 0x100) symbol = symbol << 1 | bit(&rc, p + symbol);
            out[pos++] = (unsigned char)symbol;
            state = state < 4 ? 0 : state < 10 ? state - 3 : state - 6;
            continue;
        }
        unsigned len;
        if (bit(&rc, &model.is_rep[state])) {
            if (pos == 0) return 1;
            if (!bit(&rc, &model.is_rep_g0[state])) {
                if (!bit(&rc, &model.is_rep0_long[state][pos_state])) { /* one byte at rep0 */
                    state = state < 7 ? 9 : 11;
                    out[pos] = out[pos - rep0 - 1];
                    pos++;
                    continue;
                }
            } else {
                unsigned dist;
                if (!bit(&rc, &model.is_rep_g1[state])) {
                    dist = rep1;
                } else {
                    if (!bit(&rc, &model.is_rep_g2[state])) {
                        dist = rep2;
                    } else {
                        dist = rep3;
                        rep3 = rep2;
                    }
                    rep2 = rep1;
                }
                rep1 = rep0;
                rep0 = dist;
            }
            len = length(&rc, &model.rep_length, pos_state);
            state = state < 7 ? 8 : 11;
        } else {
            rep3 = rep2, rep2 = rep1, rep1 = rep0;
            len = length(&rc, &model.length, pos_state);
            state = state < 7 ? 7 : 10;
            rep0 = distance(&rc, len);
            if (rep0 == 0xFFFFFFFFu) break; /* the end marker */
        }
        if (rep0 >= pos) return 1;
        for (len += 2; len && pos < out_size; len--, pos++) out[pos] = out[pos - rep0 - 1];
    }
    return pos != out_size;
}

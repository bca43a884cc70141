/* The intro packer's context-mixing model, shared word for word by the encoder
 * (encode.c, run at release time) and the decoder in the self-extracting stub (stub.c): one
 * source, so both sides predict exactly the same probabilities. Integer arithmetic only,
 * compiled with -fwrapv on both sides; no libc.
 *
 * Bit by bit, each byte is predicted from:
 * - eleven contexts of the bytes before it (orders 0-4 and 6, two sparse ones, the letters of
 *   the current word, and a column context for 8-byte records), each hashed with the bits of
 *   the byte so far into a table of its own. A slot holds a fast-adapting probability (its
 *   rate falls from 1/1.5 to 1/16.5 as it is seen) and the last seven bits seen there; those
 *   bits index a slower, per-context map to a second probability ("indirect" modelling: what
 *   usually follows this recent history);
 * - a match model: the byte after the longest earlier occurrence (at least MATCH_MIN bytes) of
 *   the bytes just before, with a probability learned per match length.
 * Four logistic mixers weigh those predictions in the stretched (log-odds) domain, each with
 * weights chosen by a context of its own (the bits of the byte so far and the match length;
 * the previous byte; the byte before it; the position mod 8 and the bit), and a final mixer
 * weighs the four; that goes through an adaptive probability map keyed by the previous byte.
 * The binary arithmetic coder is carry-less, 32 bits wide, with 12-bit probabilities.
 *
 * Tables are zero-initialised (static storage; the stub's are in .bss), and a zero slot means
 * "probability 1/2, never seen". */
#ifndef PACKER_MODEL_H
#define PACKER_MODEL_H
#include <stdint.h>

#define CONTEXTS 11
#define INPUTS (2 * CONTEXTS + 2)
#define TABLE_BITS 21     /* slots per context table: 2^21 (8 MiB each) */
#define SLOT_LIMIT 15     /* a slot's adaptation rate stops falling after this many updates */
#define MAP_LIMIT 127     /* the history maps' */
#define MATCH_BITS 20     /* entries of the match model's hash of earlier positions */
#define MATCH_MIN 5       /* bytes a match must have to be followed */
#define MATCH_VERIFY 32   /* the longest match length the model tells apart */
#define MIXERS 4
#define MIXER_SETS (1024 + 256 + 256 + 64) /* the weight sets of the four, one after another */
#define MIXER_SHIFT 10    /* mixer learning rate: error * input >> MIXER_SHIFT */
#define FINAL_SHIFT 13    /* the final mixer's */
#define MAX_INPUT (64u << 20)

/* Each context is the bytes chosen by its selector out of 16: the last eight bytes (bit 0: the
 * latest), the hash of the current word's letters (bits 8-11), the position mod 8 (bit 12). */
static const uint16_t CONTEXT_BYTES[CONTEXTS] = {
    0x0000, 0x0001, 0x0003, 0x0007, 0x000f, 0x003f, /* orders 0-4, 6 */
    0x0002, 0x000c,                                 /* sparse: byte 2; bytes 3-4 */
    0x0f00,                                         /* the word */
    0x0011,                                         /* bytes 1 and 5 */
    0x1080,                                         /* column: byte 8 and the position mod 8 */
};

typedef struct {
    uint8_t *out;     /* the bytes coded so far (the decoder's output) */
    uint32_t pos;     /* how many */
    uint32_t partial; /* the bits of the current byte so far, after a leading 1 */
    uint32_t nibble;  /* those of the current half of the byte, after a leading 1 */
    int bit;          /* how many of them */
    union {
        uint8_t bytes[16]; /* what CONTEXT_BYTES select from */
        struct {
            uint64_t history; /* the last eight bytes, the latest in the low byte */
            uint32_t word;    /* hash of the letters of the current word */
            uint32_t column;  /* the position mod 8 */
        };
    } seen;
    uint32_t hashes[CONTEXTS];
    uint32_t *slots[CONTEXTS], *buckets[CONTEXTS];
    uint32_t *maps[CONTEXTS];
    uint32_t *match_slot;
    int match_ptr, match_len;
    int inputs[INPUTS];
    int *weights[MIXERS];
    int mixed[MIXERS]; /* each mixer's probability, then its log-odds for the final mixer */
    int p_mix;
    uint16_t *apm;
    int apm_index, apm_weight;
} Model;

/* Logistic curve 4096/(1+e^-x) at x = -8, -7.5, ..., 8 (sandbox/release/cm.py derives it). */
static const uint16_t SQUASH_KNOTS[33] = {
    1,    2,    4,    6,    10,   17,   27,   45,   74,   120,  194,
    311,  488,  747,  1102, 1546, 2048, 2550, 2994, 3349, 3608, 3785,
    3902, 3976, 4022, 4051, 4069, 4079, 4086, 4090, 4092, 4094, 4095};

static uint32_t model_tables[CONTEXTS][1u << TABLE_BITS] __attribute__((aligned(64)));
static uint32_t model_maps[CONTEXTS][256];
static uint32_t model_match_positions[1u << MATCH_BITS];
static uint32_t model_match_map[MATCH_VERIFY * 2];
static int model_weights[MIXER_SETS][INPUTS];
static int model_final[MIXERS];
static uint16_t model_apm[65536][33];
static short model_stretch[4096];
static int model_rate[1024]; /* 2/(2n+3) in 1/65536: a count's adaptation rate */

/* Log-odds d (in 1/256 units, clamped to +-2047) to a 12-bit probability. */
static int squash(int d) {
    if (d > 2047) d = 2047;
    if (d < -2047) d = -2047;
    int w = d & 127;
    d = (d >> 7) + 16;
    return (SQUASH_KNOTS[d] * (128 - w) + SQUASH_KNOTS[d + 1] * w + 64) >> 7;
}

static void model_init(Model *m, uint8_t *out) {
    m->out = out;
    m->partial = m->nibble = 1;
    int next = 0;
    for (int x = -2047; x <= 2047; x++) /* stretch: squash's inverse */
        for (int v = squash(x); next <= v; next++) model_stretch[next] = (short)x;
    while (next < 4096) model_stretch[next++] = 2047;
    for (int n = 0; n < 1024; n++) model_rate[n] = 131072 / (2 * n + 3);
    for (int s = 0; s < MIXER_SETS; s++)
        for (int i = 0; i < INPUTS; i++) model_weights[s][i] = 1 << 14;
    for (int k = 0; k < MIXERS; k++) model_final[k] = 1 << 15;
    for (int c = 0; c < 65536; c++)
        for (int j = 0; j < 33; j++) model_apm[c][j] = (uint16_t)(squash((j - 16) * 128) * 16);
}

/* A slot's or map's probability as a 12-bit number: stored as its offset from 1/2, so that a
 * zeroed table starts at 1/2. */
static int probability(uint32_t value) { return (int)((value >> 20) ^ 0x800); }

/* The probability that the next bit is 1, in 1..4095. */
static int model_predict(Model *m) {
    for (int c = 0; c < CONTEXTS; c++) {
        if (!(m->bit & 3)) { /* a nibble's 15 slots share one 64-byte line */
            uint32_t h = (m->hashes[c] + m->partial * 0x9E3779B1u) * 0x2545F491u;
            m->buckets[c] = &model_tables[c][h >> (32 - TABLE_BITS) & ~15u];
        }
        uint32_t *slot = &m->buckets[c][m->nibble];
        m->slots[c] = slot;
        m->maps[c] = &model_maps[c][*slot & 255];
        m->inputs[c] = model_stretch[probability(*slot)];
        m->inputs[CONTEXTS + c] = model_stretch[probability(*m->maps[c])];
    }
    m->match_slot = 0;
    m->inputs[2 * CONTEXTS] = 0;
    if (m->match_len > 0) {
        int expected = m->out[m->match_ptr] | 256;
        if ((uint32_t)(expected >> (8 - m->bit)) == m->partial) {
            int len = m->match_len < MATCH_VERIFY ? m->match_len : MATCH_VERIFY - 1;
            m->match_slot = &model_match_map[len * 2 + (expected >> (7 - m->bit) & 1)];
            m->inputs[2 * CONTEXTS] = model_stretch[probability(*m->match_slot)];
        } else {
            m->match_len = 0;
        }
    }
    m->inputs[2 * CONTEXTS + 1] = 256;
    int length_class = !m->match_len ? 0 : m->match_len < 16 ? 1 : m->match_len < 32 ? 2 : 3;
    int selected[MIXERS] = {
        (int)m->partial + 256 * length_class,
        1024 + (int)(m->seen.history & 255),
        1280 + (int)(m->seen.history >> 8 & 255),
        1536 + (int)(m->pos & 7) + 8 * m->bit,
    };
    int64_t final = 0;
    for (int k = 0; k < MIXERS; k++) {
        int *w = m->weights[k] = model_weights[selected[k]];
        int64_t dot = 0;
        for (int i = 0; i < INPUTS; i++) dot += (int64_t)m->inputs[i] * w[i];
        m->mixed[k] = squash((int)(dot >> 16));
        final += (int64_t)model_stretch[m->mixed[k]] * model_final[k];
    }
    m->p_mix = squash((int)(final >> 16));
    int s = model_stretch[m->p_mix] + 2048;
    m->apm_weight = s & 127;
    m->apm_index = s >> 7;
    m->apm = model_apm[(m->partial | (uint32_t)(m->seen.history & 255) << 8) & 0xffff];
    int refined = (m->apm[m->apm_index] * (128 - m->apm_weight) +
                   m->apm[m->apm_index + 1] * m->apm_weight) >> 11;
    int p = (m->p_mix + 3 * refined) >> 2;
    return p < 1 ? 1 : p > 4095 ? 4095 : p;
}

/* A slot: the probability's offset from 1/2 (16 bits), its count (4 bits), its last bits. */
static void update_slot(uint32_t *slot, int y) {
    uint32_t v = *slot;
    int n = (v >> 8) & 15, p = (int)((v >> 16) ^ 0x8000), bits = v & 255;
    p += (int)((int64_t)((y ? 65535 : 0) - p) * model_rate[n] >> 16);
    if (n < SLOT_LIMIT) n++;
    if (!bits) bits = 1;
    bits = bits >= 128 ? 128 | ((bits << 1 | y) & 127) : bits << 1 | y;
    *slot = ((uint32_t)p ^ 0x8000) << 16 | (uint32_t)n << 8 | (uint32_t)bits;
}

/* A map entry: the probability's offset from 1/2 (22 bits) and its count (10 bits). */
static void update_map(uint32_t *entry, int y, int limit) {
    uint32_t v = *entry;
    int n = v & 1023, p = (int)((v >> 10) ^ 0x200000);
    p += (int)((int64_t)((y ? (1 << 22) - 1 : 0) - p) * model_rate[n] >> 16);
    if (n < limit) n++;
    *entry = ((uint32_t)p ^ 0x200000) << 10 | (uint32_t)n;
}


/* Learn from the coded bit `y`; after the eighth, the byte is stored and the contexts move. */
static void model_update(Model *m, int y) {
    for (int c = 0; c < CONTEXTS; c++) {
        update_slot(m->slots[c], y);
        update_map(m->maps[c], y, MAP_LIMIT);
    }
    if (m->match_slot) update_map(m->match_slot, y, MAP_LIMIT);
    for (int k = 0; k < MIXERS; k++) {
        int err = (y << 12) - m->mixed[k];
        for (int i = 0; i < INPUTS; i++) m->weights[k][i] += (m->inputs[i] * err) >> MIXER_SHIFT;
        model_final[k] += (model_stretch[m->mixed[k]] * ((y << 12) - m->p_mix)) >> FINAL_SHIFT;
    }
    int target = y ? 65535 : 0;
    m->apm[m->apm_index] += (target - m->apm[m->apm_index]) * (128 - m->apm_weight) >> 13;
    m->apm[m->apm_index + 1] += (target - m->apm[m->apm_index + 1]) * m->apm_weight >> 13;
    m->partial = m->partial << 1 | (uint32_t)y;
    m->nibble = m->nibble << 1 | (uint32_t)y;
    if (m->bit == 3) m->nibble = 1;
    if (++m->bit < 8) return;

    int byte = m->partial & 255;
    m->out[m->pos++] = (uint8_t)byte;
    m->seen.history = m->seen.history << 8 | (uint64_t)byte;
    m->partial = m->nibble = 1;
    m->bit = 0;
    int letter = byte | 32;
    m->seen.word = letter >= 'a' && letter <= 'z' ? (m->seen.word + (uint32_t)letter) * 0x3D4D51CBu : 0;
    if (m->match_len > 0) m->match_len++, m->match_ptr++;
    uint32_t *last = &model_match_positions[(uint32_t)((m->seen.history << 24) *
                                                       0x9E3779B97F4A7C15ull >> (64 - MATCH_BITS))];
    if (!m->match_len && *last) {
        int len = 0;
        while (len < MATCH_VERIFY && *last > (uint32_t)len &&
               m->out[*last - 1 - len] == m->out[m->pos - 1 - len])
            len++;
        if (len >= MATCH_MIN) m->match_len = len, m->match_ptr = (int)*last;
    }
    *last = m->pos;
    m->seen.column = m->pos & 7;
    for (int c = 0; c < CONTEXTS; c++) {
        uint32_t h = (uint32_t)c;
        for (int j = 0; j < 16; j++)
            if (CONTEXT_BYTES[c] >> j & 1) h = (h + m->seen.bytes[j] + 1) * 0x2F0B3C5Du;
        m->hashes[c] = h ^ h >> 15;
    }
}

/* The x86 filter: the 32-bit displacement after a call/jump (E8, E9) or an indirect call/jump
 * through the GOT (FF 15, FF 25) made absolute (relative to the start of the file), so that
 * every call of one function has the same bytes. Only inside [lo, hi), the machine code. */
static void x86_filter(uint8_t *b, uint32_t lo, uint32_t hi, int decode) {
    for (uint32_t i = lo; i + 6 <= hi; i++) {
        uint32_t k = b[i] == 0xe8 || b[i] == 0xe9                             ? 1
                     : b[i] == 0xff && (b[i + 1] == 0x15 || b[i + 1] == 0x25) ? 2
                                                                              : 0;
        if (!k) continue;
        uint8_t *q = b + i + k;
        uint32_t v = (uint32_t)q[0] | (uint32_t)q[1] << 8 | (uint32_t)q[2] << 16 |
                     (uint32_t)q[3] << 24;
        uint32_t next = i + k + 4;
        v = decode ? v - next : v + next;
        q[0] = (uint8_t)v, q[1] = (uint8_t)(v >> 8), q[2] = (uint8_t)(v >> 16),
        q[3] = (uint8_t)(v >> 24);
        i = next - 1;
    }
}
#endif

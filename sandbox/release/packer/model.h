/* The intro packer's context-mixing model, shared word for word by the encoder
 * (encode.c, run at release time) and the Windows stub's decoder (decode.h): one source, so
 * both sides predict exactly the same probabilities. The Linux stub (stub.S) computes the same
 * in assembly, reading this model's constants and tables from model_constants.h; a change
 * here is a change there (tests/unit/test_stub_asm.py fails until both agree). Integer
 * arithmetic only, compiled with -fwrapv on both sides; no libc.
 *
 * Bit by bit, each byte is predicted from:
 * - nineteen contexts of the bytes before it (selections of the last eight bytes, the
 *   letters of the current word, the position in 8-byte records, and inside the machine code
 *   where the byte is in its instruction, alone, with the byte before, and by parts of that
 *   state: see X86 below), each hashed with the bits of the byte so far into a table of its
 *   own. A slot holds a fast-adapting probability (its
 *   rate falls from 1/1.5 to 1/61.5 as it is seen) and the last seven bits seen there; those
 *   bits index a slower, per-context map to a second probability ("indirect" modelling: what
 *   usually follows this recent history);
 * - a match model: the byte after the longest earlier occurrence (at least MATCH_MIN bytes) of
 *   the bytes just before, with a probability learned per match length.
 * Four logistic mixers weigh those predictions in the stretched (log-odds) domain, each with
 * weights chosen by a context of its own (the bits of the byte so far and the match length;
 * the previous byte; the byte before it; the position mod 8 and the bit), and a final mixer
 * weighs the four; that goes through an adaptive probability map keyed by the previous byte.
 *
 * The stream decodes to X86_TABLES bytes of opcode tables (X86 below: the encoder writes them
 * first, so they cost the stub their packed size, not 256 bytes), then the file.
 * The binary arithmetic coder is carry-less, 32 bits wide, with 12-bit probabilities.
 *
 * Tables are zero-initialised (static storage; the stub's are in .bss), and a zero slot means
 * "probability 1/2, never seen". */
#ifndef PACKER_MODEL_H
#define PACKER_MODEL_H
#include <stdint.h>

#include "model_constants.h"


static const uint16_t CONTEXT_BYTES[CONTEXTS] = {CONTEXT_SELECTORS};

typedef struct { /* the instruction state first: short offsets from the pointer to it */
    uint32_t code_lo, code_hi; /* where the machine code is in the stream */
    struct {
        int state, left, opcode, modrm, imm, operand16, rex_w, last;
        uint32_t context;
    } x86;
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
            uint32_t column;  /* the position mod 8, then X86.context */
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
static const uint16_t SQUASH_KNOTS[33] = {SQUASH_VALUES};

static uint32_t model_tables[CONTEXTS][1u << TABLE_BITS] __attribute__((aligned(64)));
static uint32_t model_maps[CONTEXTS][256];
static uint32_t model_match_positions[1u << MATCH_BITS];
static uint32_t model_match_map[MATCH_VERIFY * 2];
/* Weights and the probability map are kept as their offsets from where they start (weights
 * 1/4, final weights 1/2, each map bin at its own point of the curve), so zeroed tables start
 * there with no code to fill them. */
static int model_weights[MIXER_SETS][INPUTS];
static int model_final[MIXERS];
static uint16_t model_apm[65536][33]; /* mod 2^16 */
static short model_stretch[4096];
static int model_rate[128]; /* 2/(2n+3) in 1/65536: a count's adaptation rate */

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
    for (int n = 0; n < 128; n++) model_rate[n] = 131072 / (2 * n + 3);
}

/* A counter's probability as a 12-bit number (see update). */
static int probability(uint32_t value) { return (int)((value >> 20) ^ 0x800); }

/* The probability map's bin `k` (0: below the mixed probability, 1: above) in 1/65536. */
static int apm_bin(const Model *m, int k) {
    int j = m->apm_index + k;
    return (uint16_t)(m->apm[j] + SQUASH_KNOTS[j] * 16);
}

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
        1536 + (m->x86.context ? m->x86.state + 2 : (int)m->pos & 1) * 8 + m->bit,
    };
    int64_t final = 0;
    for (int k = 0; k < MIXERS; k++) {
        int *w = m->weights[k] = model_weights[selected[k]];
        int64_t dot = 0;
        for (int i = 0; i < INPUTS; i++) dot += (int64_t)m->inputs[i] * (w[i] + WEIGHT_START);
        m->mixed[k] = squash((int)(dot >> 16));
        final += (int64_t)model_stretch[m->mixed[k]] * (model_final[k] + FINAL_START);
    }
    m->p_mix = squash((int)(final >> 16));
    int s = model_stretch[m->p_mix] + 2048;
    m->apm_weight = s & 127;
    m->apm_index = s >> 7;
    m->apm = model_apm[(m->partial | (uint32_t)(m->seen.history & 255) << 8) & 0xffff];
    int refined = (apm_bin(m, 0) * (128 - m->apm_weight) + apm_bin(m, 1) * m->apm_weight) >> 11;
    int p = (m->p_mix + 3 * refined) >> 2;
    return p < 1 ? 1 : p > 4095 ? 4095 : p;
}

/* A counter (a slot, a history map's entry, the match model's): the probability's offset from
 * 1/2 (bits 16-31), its count (bits 8-14, up to `limit`: the rate falls from 1/1.5 to
 * 1/(limit+1.5)), and the bits seen there (bits 0-7, shifted in from the right; once the top
 * one is set, the last seven under it: what indexes a slot's history map). */
static void update(uint32_t *counter, int y, int limit) {
    uint32_t v = *counter;
    int n = (v >> 8) & 127, p = (int)((v >> 16) ^ 0x8000), bits = v & 255;
    p += (int)((int64_t)((y ? 65535 : 0) - p) * model_rate[n] >> 16);
    if (n < limit) n++;
    bits = bits >= 128 ? 128 | ((bits << 1 | y) & 127) : bits << 1 | y;
    *counter = ((uint32_t)p ^ 0x8000) << 16 | (uint32_t)n << 8 | (uint32_t)bits;
}

/* x86-64 instructions, followed byte by byte as they are coded (so the decoder can follow them
 * too): where the next byte is in its instruction (a prefix or opcode, a ModRM or SIB byte, a
 * displacement or immediate byte and which), with the opcode, ModRM's mod and reg, REX.W and
 * the previous instruction's opcode, is one context; an opcode says what follows it.
 * X86_TABLES: a nibble per opcode of the one-byte map, then of the 0F map: bit 0 a ModRM
 * byte follows, bits 1-2 the immediate: none, one byte, four (two after 66), four or eight
 * (REX.W). Getting an instruction wrong costs bits, never correctness: both sides err alike. */
enum { X86_START, X86_ESCAPE, X86_ESCAPE2, X86_MODRM, X86_SIB, X86_FIELD };

static void x86_after_address(Model *m, int displacement) {
    if (!displacement && !m->x86.imm) {
        m->x86.last = m->x86.opcode; /* the instruction is over */
        m->x86.state = X86_START;
        m->x86.operand16 = m->x86.rex_w = 0;
        return;
    }
    m->x86.state = X86_FIELD;
    m->x86.left = displacement + m->x86.imm;
}

static void x86_opcode(Model *m, int opcode) {
    m->x86.opcode = opcode;
    int map = opcode >> 8, low = opcode & 255;
    int entry = map > 1 ? 1 | (map == 3) << 1 : m->out[map * 128 + low / 2] >> (low & 1) * 4;
    int immediate = entry >> 1 & 3;
    m->x86.imm = immediate == 1 ? 1
                 : immediate == 2 ? 4 - 2 * m->x86.operand16
                 : immediate == 3 ? 4 + 4 * m->x86.rex_w : 0;
    if (entry & 1) m->x86.state = X86_MODRM;
    else x86_after_address(m, 0);
}

static void x86_step(Model *m, int byte) {
    int mod = m->x86.modrm >> 6;
    switch (m->x86.state) {
    case X86_START:
        if ((byte & 0xf0) == 0x40) m->x86.rex_w = byte & 8;
        else if (byte == 0x66) m->x86.operand16 = 1;
        else if (byte == 0x0f) m->x86.state = X86_ESCAPE;
        else if (byte != 0xf2 && byte != 0xf3 && byte != 0x67 && byte != 0xf0 && byte != 0x64)
            x86_opcode(m, byte);
        break;
    case X86_ESCAPE:
        if (byte == 0x38 || byte == 0x3a) m->x86.state = X86_ESCAPE2, m->x86.opcode = byte;
        else x86_opcode(m, 0x100 | byte);
        break;
    case X86_ESCAPE2: x86_opcode(m, (m->x86.opcode == 0x38 ? 0x200 : 0x300) | byte); break;
    case X86_MODRM:
        m->x86.modrm = byte, mod = byte >> 6;
        if ((m->x86.opcode | 1) == 0xf7 && !(byte & 0x30)) /* test r/m, imm */
            m->x86.imm = m->x86.opcode & 1 ? 4 - 2 * m->x86.operand16 : 1;
        if (mod != 3 && (byte & 7) == 4) m->x86.state = X86_SIB;
        else x86_after_address(m, mod == 1 ? 1 : mod == 2 || (!mod && (byte & 7) == 5) ? 4 : 0);
        break;
    case X86_SIB: x86_after_address(m, mod == 1 ? 1 : mod == 2 || (!mod && (byte & 7) == 5) ? 4 : 0); break;
    default: if (!--m->x86.left) m->x86.imm = 0, x86_after_address(m, 0);
    }
    int state = m->x86.state, opcode = state == X86_START ? m->x86.last : m->x86.opcode;
    m->x86.context = (uint32_t)(state + 1) | (uint32_t)opcode << 4 |
                     (uint32_t)(state == X86_FIELD ? m->x86.left : 0) << 14 |
                     (uint32_t)(state >= X86_SIB ? m->x86.modrm >> 3 : 0) << 18 |
                     (uint32_t)(m->x86.rex_w != 0) << 23;
}

/* Learn from the coded bit `y`; after the eighth, the byte is stored and the contexts move. */
static void model_update(Model *m, int y) {
    for (int c = 0; c < CONTEXTS; c++) {
        update(m->slots[c], y, SLOT_LIMIT);
        update(m->maps[c], y, MAP_LIMIT);
    }
    if (m->match_slot) update(m->match_slot, y, MAP_LIMIT);
    for (int k = 0; k < MIXERS; k++) {
        int err = (y << 12) - m->mixed[k];
        for (int i = 0; i < INPUTS; i++) m->weights[k][i] += (m->inputs[i] * err) >> MIXER_SHIFT;
        model_final[k] += (model_stretch[m->mixed[k]] * ((y << 12) - m->p_mix)) >> FINAL_SHIFT;
    }
    int target = y ? 65535 : 0;
    m->apm[m->apm_index] += (target - apm_bin(m, 0)) * (128 - m->apm_weight) >> 13;
    m->apm[m->apm_index + 1] += (target - apm_bin(m, 1)) * m->apm_weight >> 13;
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
    if (m->pos > m->code_lo && m->pos <= m->code_hi) x86_step(m, byte);
    else m->x86.state = X86_START, m->x86.context = 0;
    m->seen.column = (m->pos & 7) | m->x86.context << 8;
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

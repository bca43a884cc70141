/* The packer model's constants (model.h), in the preprocessor's words only, so that both the
 * C (model.h, for the encoder and the Windows stub) and the Linux stub's assembly (stub.S,
 * through cpp) read them from here: one source for the numbers and tables both sides use. */
#ifndef PACKER_MODEL_CONSTANTS_H
#define PACKER_MODEL_CONSTANTS_H

#define CONTEXTS 19
#define INPUTS (2 * CONTEXTS + 2)
#define TABLE_BITS 21     /* slots per context table: 2^21 (8 MiB each) */
#define SLOT_LIMIT 60     /* a slot's adaptation rate stops falling after this many updates */
#define MAP_LIMIT 127     /* the history maps' */
#define MATCH_BITS 20     /* entries of the match model's hash of earlier positions */
#define MATCH_MIN 5       /* bytes a match must have to be followed */
#define MATCH_VERIFY 32   /* the longest match length the model tells apart */
#define MIXERS 4
#define MIXER_SETS (1024 + 256 + 256 + 64) /* the weight sets of the four, one after another */
#define MIXER_SHIFT 10    /* mixer learning rate: error * input >> MIXER_SHIFT */
#define FINAL_SHIFT 13    /* the final mixer's */
#define MAX_INPUT (64 << 20)
#define X86_TABLES 256   /* bytes of opcode tables ahead of the file (model.h's X86) */
/* where the mixers' weights start (model.h's tables hold their offsets from these) */
#define WEIGHT_START (1 << 14)
#define FINAL_START (1 << 15)

/* Each context is the bytes chosen by its selector out of 16: the last eight bytes (bit 0: the
 * latest), the hash of the current word's letters (bits 8-11), the position mod 8 (bit 12),
 * the instruction context (bits 13-15). */
#define CONTEXT_SELECTORS \
    /* chosen by a greedy search over byte selections on the bundled intro (bench/README.md) */ \
    0x1001, 0x0f01, 0x0003, 0x0006, 0x0005, 0x0060, 0x0002, 0x000c, /* bytes (1: the latest) */ \
    0x0f00, 0x0009, 0x1008,                                         /* the word; columns */ \
    0xe000, 0xe001,                                 /* the instruction; with the last byte */ \
    /* then a greedy search's next six (bench/README.md size_steps): parts of the instruction \
     * context (byte 13: the state, the opcode's low bits; 14: its high bits, the bytes left; \
     * 15: ModRM's mod and reg, REX.W), the fifth to eighth bytes back, 14 with the last byte, \
     * the position mod 8 alone */ \
    0x6000, 0x4000, 0x00f0, 0x8000, 0x4001, 0x1000

/* Logistic curve 4096/(1+e^-x) at x = -8, -7.5, ..., 8 (sandbox/release/cm.py derives it). */
#define SQUASH_VALUES \
    1,    2,    4,    6,    10,   17,   27,   45,   74,   120,  194, \
    311,  488,  747,  1102, 1546, 2048, 2550, 2994, 3349, 3608, 3785, \
    3902, 3976, 4022, 4051, 4069, 4079, 4086, 4090, 4092, 4094, 4095
#endif

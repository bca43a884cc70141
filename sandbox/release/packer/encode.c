/* The intro packer's encoder (run by sandbox/release/cm.py at release time):
 *   encode IN OUT COSTS CODE_LO CODE_HI
 *   encode -d PAYLOAD OUT
 * codes IN (model.h's X86_TABLES, then the file) with model.h (the model the stub decodes
 * with) into OUT, the stub's payload: IN's size, the machine code's range [CODE_LO, CODE_HI)
 * in IN for the x86 filter and model, IN's check (decode.h's cm_check), then the coded bits.
 * COSTS gets one float32 per input byte: the bits the coder spent on it (-log2 of the
 * probabilities it gave that byte's bits), which the size profile adds up per function and
 * per data part. With -d it decodes PAYLOAD as the stubs do (decode.h) and writes what follows
 * the opcode tables: the packers' check that a stream round-trips. Exit status 0, or 1 with a
 * message. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "decode.h"

static int fail(const char *what, const char *path) {
    fprintf(stderr, "encode: %s %s\n", what, path);
    return 1;
}

static void put32(uint8_t *p, uint32_t v) {
    for (int i = 0; i < 4; i++) p[i] = (uint8_t)(v >> 8 * i);
}

static uint8_t data[MAX_INPUT + 1] __attribute__((aligned(64))); /* or a Payload */
static uint8_t model_out[MAX_INPUT];
static Model m;

/* The -d mode: PAYLOAD decoded into OUT (the file after the opcode tables). */
static int decode_file(const char *in, const char *out) {
    FILE *f = fopen(in, "rb");
    if (!f) return fail("cannot read", in);
    size_t size = fread(data, 1, MAX_INPUT - 4, f); /* zeros after: the coder reads past */
    fclose(f);
    const Payload *payload = (const Payload *)data;
    if (size < sizeof *payload || payload->size > MAX_INPUT || payload->size < X86_TABLES ||
        payload->code_lo > payload->code_hi || payload->code_hi > payload->size)
        return fail("not a payload:", in);
    if (cm_decode(payload, &m, model_out, data + size + 4)) return fail("damaged payload:", in);
    FILE *o = fopen(out, "wb");
    if (!o) return fail("cannot write", out);
    size_t n = payload->size - X86_TABLES;
    int bad = fwrite(model_out + X86_TABLES, 1, n, o) != n;
    bad |= fclose(o) != 0;
    return bad ? fail("cannot write", out) : 0;
}

int main(int argc, char **argv) {
    if (argc == 4 && !strcmp(argv[1], "-d")) return decode_file(argv[2], argv[3]);
    if (argc != 6) {
        fputs("usage: encode IN OUT COSTS CODE_LO CODE_HI | encode -d PAYLOAD OUT\n", stderr);
        return 2;
    }
    FILE *f = fopen(argv[1], "rb");
    if (!f) return fail("cannot read", argv[1]);
    size_t size = fread(data, 1, sizeof data, f);
    fclose(f);
    if (size > MAX_INPUT) return fail("too large (over 64 MiB):", argv[1]);
    uint32_t lo = (uint32_t)strtoul(argv[4], NULL, 0), hi = (uint32_t)strtoul(argv[5], NULL, 0);
    if (lo > hi || hi > size) return fail("code range outside the input:", argv[1]);
    uint32_t check = cm_check(data, (uint32_t)size);
    x86_filter(data, lo, hi, 0);

    model_init(&m, model_out);
    m.code_lo = lo, m.code_hi = hi;
    uint8_t *out = malloc(size + size / 2 + 64);
    float *costs = calloc(size + 1, sizeof(float));
    if (!out || !costs) return fail("out of memory for", argv[1]);
    put32(out, (uint32_t)size), put32(out + 4, lo), put32(out + 8, hi), put32(out + 12, check);
    size_t n = 16;
    uint32_t x1 = 0, x2 = 0xffffffff;
    for (size_t i = 0; i < size; i++) {
        for (int j = 7; j >= 0; j--) {
            int y = data[i] >> j & 1, p = model_predict(&m);
            costs[i] -= (float)log2(y ? p / 4096.0 : 1.0 - p / 4096.0);
            uint32_t mid = x1 + (uint32_t)(((uint64_t)(x2 - x1) * (uint32_t)p) >> 12);
            if (y) x2 = mid; else x1 = mid + 1;
            model_update(&m, y);
            while (!((x1 ^ x2) >> 24)) out[n++] = (uint8_t)(x2 >> 24), x1 <<= 8, x2 = x2 << 8 | 255;
        }
    }
    /* One byte strictly inside [x1, x2] at the top ends it: the decoder reads zeros after. */
    out[n++] = (uint8_t)((x1 >> 24) + 1);
    FILE *o = fopen(argv[2], "wb"), *c = fopen(argv[3], "wb");
    if (!o || !c) return fail("cannot write", !o ? argv[2] : argv[3]);
    int bad = fwrite(out, 1, n, o) != n || fwrite(costs, sizeof(float), size, c) != size;
    bad |= fclose(o) != 0;
    bad |= fclose(c) != 0;
    return bad ? fail("cannot write", argv[2]) : 0;
}

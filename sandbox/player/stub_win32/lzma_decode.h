/* A raw LZMA1 stream decoder (what Python's lzma writes with FORMAT_RAW and FILTER_LZMA1):
 * no header, the literal/position bits given by the caller, the unpacked size known. Small
 * and freestanding (no C runtime), for the packed intro's stub; the host build of the same
 * file is what the tests and the benchmark run. */
#ifndef LZMA_DECODE_H
#define LZMA_DECODE_H
#include <stddef.h>

/* The most literal-context plus literal-position bits the decoder has tables for. */
#define LZMA_MAX_LC_LP 4

/* Decode `in` into the `out_size` bytes of `out`; 0 on success, 1 for a corrupt stream or
 * lc + lp over LZMA_MAX_LC_LP. */
int lzma_decode(const unsigned char *in, size_t in_size, unsigned char *out, size_t out_size,
                int lc, int lp, int pb);
#endif

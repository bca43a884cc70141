/* What the packer (sandbox/release/pack_pe.py) tells the stub about its payload: the
 * generated payload.c defines both. */
#ifndef STUB_H
#define STUB_H
typedef struct {
    unsigned packed_size, unpacked_size; /* of the LZMA stream; of the player's PE file */
    unsigned char lc, lp, pb;            /* the stream's literal/position bits */
    unsigned call_start, call_end; /* the file range whose call targets were made absolute */
} PayloadInfo;

extern const PayloadInfo payload_info;
extern const unsigned char payload[];
#endif

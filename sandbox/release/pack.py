"""Pack the stripped player into one self-extracting file: a shell dropper ahead of an LZMA
stream, the way Linux intros are packed.

The dropper is `#!/bin/sh` and one line: it unpacks everything after its second line into
/tmp, runs that with the intro's arguments, removes it and exits with its status. `xzcat`
(xz-utils, installed on Debian by default) reads both formats tried, and the smaller wins:
- `.lzma` ("LZMA-alone"): a 13-byte header, LZMA1;
- `.xz` with the x86 BCJ filter ahead of LZMA2: ~60 bytes of container, but BCJ turns the
  relative targets of calls and jumps into absolute ones, so repeated calls to one function
  become repeated bytes (on this player's code it saves more than the container costs).
The literal/position bits are tuned per build: lp=0 (x86 code and these tables are byte
streams), every lc and pb.
"""

from __future__ import annotations

import itertools
import lzma
import os
from dataclasses import dataclass
from pathlib import Path

from sandbox.atomic import write_atomic

DROPPER = b'#!/bin/sh\na=/tmp/I$$;sed 1,2d "$0"|xzcat>$a;chmod +x $a;$a "$@";r=$?;rm $a;exit $r\n'
LITERAL_CONTEXT_BITS = range(0, 5)
POSITION_BITS = range(0, 3)


@dataclass(frozen=True)
class Packed:
    """The packed file's parts: the dropper and the LZMA stream, and the options that won."""

    dropper: int
    payload: int
    options: str

    @property
    def total(self) -> int:
        return self.dropper + self.payload


def _lzma_options(data: bytes, lc: int, pb: int) -> dict:
    return {
        "preset": 9 | lzma.PRESET_EXTREME,
        "dict_size": max(1 << 16, 1 << (len(data) - 1).bit_length()),
        "lc": lc,
        "lp": 0,
        "pb": pb,
        "nice_len": 273,
    }


def lzma_alone(data: bytes, lc: int, pb: int) -> bytes:
    """`data` as an LZMA-alone stream at preset 9e with the given literal/position bits."""
    lzma1 = {"id": lzma.FILTER_LZMA1, **_lzma_options(data, lc, pb)}
    return lzma.compress(data, format=lzma.FORMAT_ALONE, filters=[lzma1])


def xz_x86(data: bytes, lc: int, pb: int) -> bytes:
    """`data` as an .xz stream (no check): x86 BCJ, then LZMA2 at preset 9e."""
    lzma2 = {"id": lzma.FILTER_LZMA2, **_lzma_options(data, lc, pb)}
    filters = [{"id": lzma.FILTER_X86}, lzma2]
    return lzma.compress(data, format=lzma.FORMAT_XZ, check=lzma.CHECK_NONE, filters=filters)


def smallest_stream(data: bytes) -> tuple[bytes, str]:
    """The smallest stream of `data` over both formats and the lc/pb grid, and its options."""
    best, best_options = b"", ""
    formats = (("lzma1 (.lzma)", lzma_alone), ("x86 BCJ + lzma2 (.xz)", xz_x86))
    for (name, compress), lc, pb in itertools.product(formats, LITERAL_CONTEXT_BITS, POSITION_BITS):
        stream = compress(data, lc, pb)
        if not best or len(stream) < len(best):
            best, best_options = stream, f"{name} preset 9e, lc={lc} lp=0 pb={pb}"
    return best, best_options


def pack(elf: Path, out: Path) -> Packed:
    """Write the self-extracting `out` (mode 755) from the executable `elf`."""
    data = elf.read_bytes()
    stream, options = smallest_stream(data)
    if lzma.decompress(stream) != data:
        raise AssertionError("LZMA round trip failed")  # liblzma bug: never expected
    write_atomic(out, DROPPER + stream)
    os.chmod(out, 0o755)
    return Packed(len(DROPPER), len(stream), options)

"""Pack the stripped player into one self-extracting file: a shell dropper ahead of an LZMA
stream, the way Linux intros are packed.

The dropper is `#!/bin/sh` and one line: it unpacks everything after its second line into
/tmp, runs that with the intro's arguments, removes it and exits with its status. `xzcat`
(xz-utils, installed on Debian by default) reads the `.lzma` ("LZMA-alone") format, whose
header is 13 bytes against the `.xz` container's ~60. The LZMA1 literal/position bits
(lc, lp, pb) are tuned per build: x86 code is byte-aligned, so small lp/pb usually win.
"""

from __future__ import annotations

import itertools
import lzma
import os
from dataclasses import dataclass
from pathlib import Path

from sandbox.atomic import write_atomic

DROPPER = (
    b"#!/bin/sh\n"
    b'a=/tmp/I$$;sed 1,2d "$0"|xzcat>$a;chmod +x $a;$a "$@";r=$?;rm $a;exit $r\n'
)
# lc + lp <= 4 in liblzma's LZMA1; these cover what helps code and data of this kind.
LITERAL_CONTEXT_BITS = range(0, 5)
LITERAL_POSITION_BITS = range(0, 3)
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


def lzma_alone(data: bytes, lc: int, lp: int, pb: int) -> bytes:
    """`data` as an LZMA-alone stream at preset 9e with the given literal/position bits."""
    dict_size = max(1 << 16, 1 << (len(data) - 1).bit_length())
    options = {
        "id": lzma.FILTER_LZMA1,
        "preset": 9 | lzma.PRESET_EXTREME,
        "dict_size": dict_size,
        "lc": lc,
        "lp": lp,
        "pb": pb,
        "nice_len": 273,
    }
    return lzma.compress(data, format=lzma.FORMAT_ALONE, filters=[options])


def smallest_stream(data: bytes) -> tuple[bytes, str]:
    """The smallest LZMA-alone stream of `data` over the lc/lp/pb grid, and its options."""
    best, best_options = b"", ""
    for lc, lp, pb in itertools.product(
        LITERAL_CONTEXT_BITS, LITERAL_POSITION_BITS, POSITION_BITS
    ):
        if lc + lp > 4:
            continue
        stream = lzma_alone(data, lc, lp, pb)
        if not best or len(stream) < len(best):
            best, best_options = stream, f"lzma1 preset 9e, lc={lc} lp={lp} pb={pb}"
    return best, best_options


def pack(elf: Path, out: Path) -> Packed:
    """Write the self-extracting `out` (mode 755) from the executable `elf`."""
    data = elf.read_bytes()
    stream, options = smallest_stream(data)
    if lzma.decompress(stream, format=lzma.FORMAT_ALONE) != data:
        raise AssertionError("LZMA round trip failed")  # liblzma bug: never expected
    write_atomic(out, DROPPER + stream)
    os.chmod(out, 0o755)
    return Packed(len(DROPPER), len(stream), options)

"""The names GLSL itself owns (keywords, types, qualifiers, built-in functions and variables, up
to GLSL 4.60) and short names to give a program's own identifiers: what the minifier must never
rename, and what it may rename to (sandbox/release/glsl/rename.py)."""

from __future__ import annotations

import itertools
import string
from collections.abc import Iterator


def _words(text: str) -> frozenset[str]:
    return frozenset(text.split())


KEYWORDS = _words(
    """
    attribute const uniform varying buffer shared coherent volatile restrict readonly writeonly
    atomic_uint layout centroid flat smooth noperspective patch sample invariant precise break
    continue do for while switch case default if else subroutine in out inout true false
    discard return lowp mediump highp precision struct void bool int uint float double
    defined asm class union enum typedef template this resource goto inline noinline public
    static extern external interface long short half fixed unsigned superp input output
    filter sizeof cast namespace using common partition active demote
    """
)
_SIZES = ("2", "3", "4")
_DIMENSIONS = ("1D", "2D", "3D", "Cube", "2DRect", "Buffer", "2DMS", "1DArray", "2DArray",
               "CubeArray", "2DMSArray")  # fmt: skip
TYPES = frozenset(
    [f"{p}vec{n}" for p in ("", "b", "i", "u", "d", "h", "f") for n in _SIZES]
    + [f"{p}mat{a}" for p in ("", "d", "h", "f") for a in _SIZES]
    + [f"{p}mat{a}x{b}" for p in ("", "d", "h", "f") for a in _SIZES for b in _SIZES]
    + [
        f"{p}{kind}{dim}{suffix}"
        for p in ("", "i", "u")
        for kind in ("sampler", "image", "texture")
        for dim in _DIMENSIONS
        for suffix in ("", "Shadow")
    ]
    + ["sampler", "samplerShadow", "subpassInput", "subpassInputMS"]
)
FUNCTIONS = _words(
    """
    radians degrees sin cos tan asin acos atan sinh cosh tanh asinh acosh atanh pow exp log exp2
    log2 sqrt inversesqrt abs sign floor trunc round roundEven ceil fract mod modf min max clamp
    mix step smoothstep isnan isinf floatBitsToInt floatBitsToUint intBitsToFloat uintBitsToFloat
    fma frexp ldexp packUnorm2x16 packSnorm2x16 packUnorm4x8 packSnorm4x8 unpackUnorm2x16
    unpackSnorm2x16 unpackUnorm4x8 unpackSnorm4x8 packHalf2x16 unpackHalf2x16 packDouble2x32
    unpackDouble2x32 length distance dot cross normalize ftransform faceforward reflect refract
    matrixCompMult outerProduct transpose determinant inverse lessThan lessThanEqual greaterThan
    greaterThanEqual equal notEqual any all not uaddCarry usubBorrow umulExtended imulExtended
    bitfieldExtract bitfieldInsert bitfieldReverse bitCount findLSB findMSB textureSize
    textureQueryLod textureQueryLevels textureSamples texture textureProj textureLod
    textureOffset texelFetch texelFetchOffset textureProjOffset textureLodOffset textureProjLod
    textureProjLodOffset textureGrad textureGradOffset textureProjGrad textureProjGradOffset
    textureGather textureGatherOffset textureGatherOffsets texture1D texture1DProj texture1DLod
    texture1DProjLod texture2D texture2DProj texture2DLod texture2DProjLod texture3D
    texture3DProj texture3DLod texture3DProjLod textureCube textureCubeLod shadow1D shadow2D
    shadow1DProj shadow2DProj shadow1DLod shadow2DLod shadow1DProjLod shadow2DProjLod
    atomicCounterIncrement atomicCounterDecrement atomicCounter atomicAdd atomicMin atomicMax
    atomicAnd atomicOr atomicXor atomicExchange atomicCompSwap imageSize imageSamples imageLoad
    imageStore imageAtomicAdd imageAtomicMin imageAtomicMax imageAtomicAnd imageAtomicOr
    imageAtomicXor imageAtomicExchange imageAtomicCompSwap dFdx dFdy dFdxFine dFdyFine
    dFdxCoarse dFdyCoarse fwidth fwidthFine fwidthCoarse interpolateAtCentroid
    interpolateAtSample interpolateAtOffset noise1 noise2 noise3 noise4 EmitStreamVertex
    EndStreamPrimitive EmitVertex EndPrimitive barrier memoryBarrier memoryBarrierAtomicCounter
    memoryBarrierBuffer memoryBarrierShared memoryBarrierImage groupMemoryBarrier
    subpassLoad anyInvocation allInvocations allInvocationsEqual main
    """
)
LAYOUT = _words(
    """
    location component binding offset index std140 std430 packed shared row_major column_major
    origin_upper_left pixel_center_integer early_fragment_tests triangles quads isolines
    equal_spacing fractional_even_spacing fractional_odd_spacing cw ccw point_mode points lines
    lines_adjacency triangles_adjacency invocations line_strip triangle_strip max_vertices
    stream vertices xfb_buffer xfb_stride xfb_offset local_size_x local_size_y local_size_z
    depth_any depth_greater depth_less depth_unchanged
    """
)
RESERVED = KEYWORDS | TYPES | FUNCTIONS | LAYOUT


def is_reserved(name: str) -> bool:
    """GLSL's own: a keyword, type, qualifier, built-in function, `gl_`/`GL_` name or macro."""
    return name in RESERVED or name.startswith(("gl_", "GL_", "__"))


def short_names(taken: set[str]) -> Iterator[str]:
    """a, b, ..., Z, then aa, ab, ...: the shortest names first, none GLSL's or in `taken`."""
    first = string.ascii_letters
    rest = string.ascii_letters + string.digits + "_"
    for length in itertools.count(1):
        for head in first:
            for tail in itertools.product(rest, repeat=length - 1):
                name = head + "".join(tail)
                if not is_reserved(name) and name not in taken and "__" not in name:
                    yield name

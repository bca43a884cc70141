"""GL entry points moderngl does not wrap, called through the context's own loader."""

from __future__ import annotations

import ctypes
from collections.abc import Callable
from typing import Any

import moderngl

Loader = Callable[[str], int]


def context_loader(ctx: moderngl.Context) -> Loader | None:
    """moderngl's function loader for `ctx` (a private attribute: None where it is gone)."""
    loader = getattr(getattr(ctx, "mglo", None), "_context", None)
    return getattr(loader, "load_opengl_function", None)


def gl_function(load: Loader, name: str, result: Any, *args: Any) -> Any:
    """The GL function `name` as a ctypes callable; LookupError where the driver lacks it."""
    address = load(name)
    if not address:
        raise LookupError(name)
    return ctypes.CFUNCTYPE(result, *args)(address)

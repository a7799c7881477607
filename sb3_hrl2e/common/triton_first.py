"""Load triton's native library so that rendering and training work in any order in one process.

The cause (seen with the default torch wheel, which depends on triton, and Mesa's EGL): creating
a MuJoCo EGL context makes Mesa ``dlopen`` its llvmpipe driver (``swrast_dri.so``) with
``RTLD_GLOBAL``, which puts the system's ``libLLVM-15.so`` in the process' global symbol scope.
``triton/_C/libtriton.so`` bundles its own, newer LLVM and exports those symbols with default
visibility. Loaded later (torch imports triton lazily, e.g. in ``torch.optim.Adam`` through
``torch._dynamo``), the dynamic linker binds ~12,000 of libtriton's LLVM references to the
global libLLVM-15 first (``LD_DEBUG=bindings``), ``llvm::DebugCounter::instance()`` included;
libtriton's static initialiser (``PassBuilder.cpp``) then inserts into LLVM 15's object with its
own LLVM's layout and crashes in ``free`` (gdb backtrace). Loaded before the context, libtriton
binds to itself and nothing goes wrong.

:func:`preload_triton` (called when ``sb3_hrl2e`` is imported) loads libtriton now: as Python's
import would (``RTLD_LOCAL``) when no LLVM is in the global scope yet, and with ``RTLD_DEEPBIND``
(its own symbols first) when a GL context already put one there. Python's later ``import
triton`` reuses the loaded library. Without triton (CPU torch builds) it only looks the package up.
"""

from __future__ import annotations

import ctypes
import importlib.machinery
import importlib.util
import os
import sys
from pathlib import Path
from typing import Optional

# a symbol that every LLVM shared library defines, and the one libtriton's initialiser crashes on
_LLVM_SYMBOL = "_ZN4llvm12DebugCounter8instanceEv"


def _libtriton_path() -> Optional[Path]:
    """``triton/_C/libtriton<suffix>`` of the installed triton (found without importing it), or None."""
    spec = importlib.util.find_spec("triton")
    if spec is None or not spec.origin:
        return None
    folder = Path(spec.origin).parent / "_C"
    for suffix in importlib.machinery.EXTENSION_SUFFIXES:
        if (folder / f"libtriton{suffix}").is_file():
            return folder / f"libtriton{suffix}"
    return None


def llvm_in_global_scope() -> bool:
    """Whether some library loaded with ``RTLD_GLOBAL`` (Mesa's libLLVM after a GL context) exports LLVM."""
    return hasattr(ctypes.CDLL(None), _LLVM_SYMBOL)


def preload_triton() -> None:
    """Load libtriton unless triton is absent, already imported, or the platform has no ``dlopen``
    flags; a library that does not load is left to triton's own import (torch handles its failure)."""
    if "triton" in sys.modules or not hasattr(os, "RTLD_DEEPBIND"):
        return
    path = _libtriton_path()
    if path is None:
        return
    mode = os.RTLD_LOCAL | (os.RTLD_DEEPBIND if llvm_in_global_scope() else 0)
    try:
        ctypes.CDLL(os.fspath(path), mode=mode)
    except OSError:
        pass

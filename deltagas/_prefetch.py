"""A software-prefetch hint for numba kernels (DSMC pair batches, MD next events).

``prefetch(arr, i)`` asks the CPU to bring the cache line holding ``arr[i]`` (a 1-d array) or the start
of row ``arr[i]`` (an n-d array) into all cache levels; it is a hint, never a load, and never faults.
Under ``NUMBA_DISABLE_JIT=1`` (coverage runs) it is a no-op Python function.
"""

from __future__ import annotations

import functools
import glob
import os

import numba
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic


def _prefetch_codegen(ncols):
    """Code of a prefetch of the element whose first ``1 + ncols`` indices are the call's index arguments
    (the rest 0)."""
    def codegen(context, builder, signature, args):
        aryty = signature.args[0]
        idxty = types.intp
        ary = context.make_array(aryty)(context, builder, args[0])
        zero = context.get_constant(idxty, 0)
        idx = [context.cast(builder, a, t, idxty) for a, t in zip(args[1:], signature.args[1:])]
        ptr = cgutils.get_item_pointer(context, builder, aryty, ary, idx + [zero] * (aryty.ndim - 1 - ncols),
                                       wraparound=False)
        i8p = ir.IntType(8).as_pointer()
        fnty = ir.FunctionType(ir.VoidType(), [i8p, ir.IntType(32), ir.IntType(32), ir.IntType(32)])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.prefetch.p0i8")
        i32 = ir.IntType(32)
        builder.call(fn, [builder.bitcast(ptr, i8p), ir.Constant(i32, 0), ir.Constant(i32, 3), ir.Constant(i32, 1)])
        return context.get_dummy_value()

    return codegen


@intrinsic
def prefetch(typingctx, arr, idx):
    """Software prefetch (read, high locality) of ``arr[idx]`` (1-d) or of row ``arr[idx]`` (n-d)."""
    return types.void(arr, idx), _prefetch_codegen(0)


@intrinsic
def prefetch_at(typingctx, arr, idx, col):
    """Software prefetch of ``arr[idx, col]`` (2-d) or of the start of ``arr[idx, col]`` (n-d, n > 2): a
    later cache line of a long row."""
    return types.void(arr, idx, col), _prefetch_codegen(1)


#: last-level cache assumed where the host does not say (bytes; the 16 MB of the machines this was tuned on)
DEFAULT_CACHE_BYTES = 16 << 20


def _size_bytes(text):
    """A sysfs cache size ("16384K", "2M", "512") in bytes."""
    text = text.strip().upper()
    scale = {"K": 1 << 10, "M": 1 << 20, "G": 1 << 30}.get(text[-1:], 1)
    return int(text.rstrip("KMG")) * scale


@functools.lru_cache(maxsize=None)
def last_level_cache_bytes(root="/sys/devices/system/cpu/cpu0/cache"):
    """Size of the largest data (or unified) cache of CPU 0, in bytes, from Linux's sysfs; the
    ``DEFAULT_CACHE_BYTES`` where that is not readable (another OS, a container without /sys)."""
    best = 0
    for d in glob.glob(os.path.join(root, "index*")):
        try:
            with open(os.path.join(d, "type")) as f:
                if f.read().strip() == "Instruction":
                    continue
            with open(os.path.join(d, "size")) as f:
                best = max(best, _size_bytes(f.read()))
        except (OSError, ValueError):
            continue
    return best or DEFAULT_CACHE_BYTES


if numba.config.DISABLE_JIT:  # pure-Python runs (coverage): an intrinsic cannot run there; a hint may vanish
    def prefetch(arr, idx):  # noqa: F811
        """No-op stand-in of the prefetch hint under NUMBA_DISABLE_JIT=1."""

    def prefetch_at(arr, idx, col):  # noqa: F811
        """No-op stand-in of the prefetch hint under NUMBA_DISABLE_JIT=1."""

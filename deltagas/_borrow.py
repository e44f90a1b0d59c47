"""A borrowed view of an array for numba kernels: the same data, shape and strides, without a reference to
the array's memory (a null meminfo).

numba passes an array to a compiled function with its meminfo, and a callee that is not inlined takes a
reference to every array argument on entry and drops it on exit: an atomic increment and decrement per array
and call, which also drain the store buffer.  A kernel that calls a function once per cell pays that once per
cell (the slab DSMC: 11 arrays, 22 atomic updates per cell of about 40 particles).  A borrowed view passes the
same array with nothing to count.

``borrow(a)`` keeps nothing alive: it is valid only while ``a`` itself is alive, so it is for the hot calls
inside one kernel, never for an array that is returned or stored.
"""

from __future__ import annotations

import numba
from numba import types
from numba.extending import intrinsic


@intrinsic
def borrow(typingctx, arr):
    """``arr`` (an array) with no meminfo and no parent: the same data, shape, strides and type."""
    if not isinstance(arr, types.Array):
        return None

    def codegen(context, builder, signature, args):
        aryty = signature.args[0]
        src = context.make_array(aryty)(context, builder, args[0])
        dst = context.make_array(signature.return_type)(context, builder)
        context.populate_array(dst, data=src.data, shape=src.shape, strides=src.strides, itemsize=src.itemsize,
                               meminfo=None, parent=None)
        return dst._getvalue()

    return arr(arr), codegen


if numba.config.DISABLE_JIT:  # pure-Python runs (coverage): an intrinsic cannot run there; the array itself
    def borrow(arr):  # noqa: F811
        """The array itself (under NUMBA_DISABLE_JIT=1 there is no reference counting to avoid)."""
        return arr

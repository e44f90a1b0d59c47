"""Thread limits of the linear-algebra libraries, for runs that are given a thread count.

A sweep runs one worker per core, and a user may run two analyses side by side. The fits of a heat run (least
squares and their SVDs) would then take one BLAS thread per core each and oversubscribe the cores: with the
machine loaded, the SVDs of an elastic heat job's fits took about 8 times their one-thread time (docs/dsmc.md,
"Benchmark").
"""

from __future__ import annotations

import contextlib
import functools


def blas_threads(n):
    """A context holding the BLAS libraries (OpenBLAS, MKL: numpy's and scipy's linear algebra) to ``n``
    threads (nothing without threadpoolctl)."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        return contextlib.nullcontext()
    return threadpool_limits(limits=n, user_api="blas")


def holds_blas_to_threads(func):
    """Decorate a function with a ``threads`` keyword: when it is given (not None), BLAS runs on that many
    threads inside the call (:func:`blas_threads`), and its former limit is restored afterwards."""
    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        n = kwargs.get("threads")
        with blas_threads(int(n)) if n else contextlib.nullcontext():
            return func(*args, **kwargs)

    return wrapper

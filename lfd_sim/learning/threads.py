"""One BLAS/OpenMP thread for the small fits of this package, including scikit-learn's.

threadpoolctl limits only the native thread pools already loaded when a limit is entered.
scikit-learn loads its OpenMP runtime with its compiled modules, on first import; a limit
entered before that import left its K-means at one thread per core. Two worker processes
on two cores then ran four spinning OpenMP threads, and K-means became ~100x slower
(150 ms instead of 1.5 ms per call, measured): an exhaustive table of 500 fits took 49 s
on two workers against 13 s in one process.

The package's own fits use no OpenMP (numpy K-means and EM, OpenBLAS products), so
:func:`single_threaded` loads numpy's and scipy's BLAS before its limit but not
scikit-learn (~0.5 s, the larger part of a fresh ``learn_path``). Code that calls
scikit-learn inside the limit calls :func:`limit_late_pools` after importing it.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

from threadpoolctl import threadpool_limits

#: Per single_threaded() context entered and not yet left, the limits
#: limit_late_pools() added inside it, restored when it exits.
_late: list[list[threadpool_limits]] = []


@contextlib.contextmanager
def single_threaded() -> Iterator[None]:
    """A context limiting every native thread pool this package uses to one thread.

    Small GMM fits are faster on one thread, and worker processes are the parallelism.
    A pool loaded inside it (scikit-learn's OpenMP runtime) is limited from the
    :func:`limit_late_pools` call that follows its import until the context exits.
    """
    import numpy  # noqa: F401  # numpy's and scipy's OpenBLAS exist before the limit
    import scipy.linalg  # noqa: F401

    with threadpool_limits(1):
        _late.append([])
        try:
            yield
        finally:
            for limits in reversed(_late.pop()):
                limits.restore_original_limits()


def limit_late_pools() -> None:
    """Inside :func:`single_threaded`, limit to one thread the pools loaded since it was
    entered (until it exits); outside it, do nothing. Call it after a lazy import of a
    library with its own thread pool (scikit-learn)."""
    if _late:
        _late[-1].append(threadpool_limits(1))

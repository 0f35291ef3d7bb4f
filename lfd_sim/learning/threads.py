"""One BLAS/OpenMP thread for the small fits of this package, including scikit-learn's.

threadpoolctl limits only the native thread pools already loaded when a limit is entered.
scikit-learn is imported lazily (on the first K-means), and with it the OpenMP runtime its
K-means runs on; a limit entered before that import leaves K-means at one thread per core.
Two worker processes on two cores then run four spinning OpenMP threads, and K-means
became ~100x slower (150 ms instead of 1.5 ms per call, measured): an exhaustive table of
500 fits took 49 s on two workers against 13 s in one process. Entering the limit through
:func:`single_threaded` loads scikit-learn's runtime first, so the limit covers it.
"""

from __future__ import annotations

from threadpoolctl import threadpool_limits


def single_threaded() -> threadpool_limits:
    """A context manager limiting every native thread pool this package uses to one thread.

    Small GMM fits are faster on one thread, and worker processes are the parallelism.
    Costs one scikit-learn import (~0.5 s) the first time it is called in a process.
    """
    import sklearn.cluster  # noqa: F401  # loads the OpenMP runtime, so the limit applies to it

    return threadpool_limits(1)

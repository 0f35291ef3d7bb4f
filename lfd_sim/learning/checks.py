"""Input checks shared by the learning layer and the layers above it (sim, baselines):
one place for the wording of errors."""

from __future__ import annotations

import numpy as np

from lfd_sim.errors import InvalidInputError


def as_finite_array(
    value: object,
    name: str,
    *,
    ndim: int | None = None,
    last_dim: int | None = None,
    error: type[InvalidInputError] = InvalidInputError,
) -> np.ndarray:
    """Return ``value`` as a float64 array after checking its shape and finiteness.

    Args:
        value: Anything ``numpy.asarray`` accepts.
        name: Name used in error messages, e.g. ``"demos"``.
        ndim: Required number of dimensions, if any.
        last_dim: Required size of the last axis, if any.
        error: Exception class to raise (a subclass of :class:`InvalidInputError`).

    Raises:
        InvalidInputError: (or ``error``) with the expected and received shape or values.
    """
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise error(f"{name} must be a numeric array, got {type(value).__name__}: {exc}") from None
    if ndim is not None and array.ndim != ndim:
        raise error(f"{name} must have {ndim} dimensions, got shape {array.shape}")
    if last_dim is not None and (array.ndim == 0 or array.shape[-1] != last_dim):
        raise error(f"{name} must have size {last_dim} on its last axis, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        bad = int(np.size(array) - np.count_nonzero(np.isfinite(array)))
        raise error(
            f"{name} must be finite, but {bad} of {array.size} values are NaN or infinite; "
            "drop or repair those samples before passing them in"
        )
    return array


def as_rng(rng: int | np.random.Generator | np.random.SeedSequence | None) -> np.random.Generator:
    """Normalise a seed-like argument into a :class:`numpy.random.Generator`.

    ``None`` is refused: randomness in lfd-sim is always explicit, so that the same
    seed gives bit-identical results.
    """
    if isinstance(rng, np.random.Generator):
        return rng
    if isinstance(rng, np.random.SeedSequence):
        return np.random.default_rng(rng)
    if isinstance(rng, int | np.integer) and not isinstance(rng, bool) and int(rng) >= 0:
        return np.random.default_rng(int(rng))
    raise InvalidInputError(
        "rng must be a non-negative int seed, a numpy.random.SeedSequence or a "
        f"numpy.random.Generator, got {rng!r}; pass a seed explicitly"
    )


def as_seed_sequence(seed: int | np.random.SeedSequence) -> np.random.SeedSequence:
    """Normalise a run seed into a :class:`numpy.random.SeedSequence`."""
    if isinstance(seed, np.random.SeedSequence):
        return seed
    if isinstance(seed, int | np.integer) and not isinstance(seed, bool) and int(seed) >= 0:
        return np.random.SeedSequence(int(seed))
    raise InvalidInputError(
        f"seed must be a non-negative int or a numpy.random.SeedSequence, got {seed!r}"
    )

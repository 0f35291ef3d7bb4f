"""The index space of the search: the grid mu_noise x sigma_noise x K (``docs/DEFINITIONS.md``)."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from lfd_sim.errors import SearchSpaceError

#: An index: positions (i_mu, i_sigma, i_k) in the three value lists.
Index = tuple[int, int, int]
AXES: tuple[str, str, str] = ("mu_noise", "sigma_noise", "n_components")


def _values(values: Sequence[float], name: str) -> tuple[float, ...]:
    arr = np.asarray(values, dtype=np.float64).reshape(-1)
    if arr.size == 0:
        raise SearchSpaceError(f"the search range {name} is empty; give at least one value")
    if not np.all(np.isfinite(arr)):
        raise SearchSpaceError(f"{name} must hold finite values, got {list(values)!r}")
    if np.unique(arr).size != arr.size:
        raise SearchSpaceError(f"{name} has repeated values: {list(values)!r}")
    return tuple(float(v) for v in np.sort(arr))


@dataclass(frozen=True)
class SearchSpace:
    """Cartesian grid of (mu_noise [mm], sigma_noise [mm], K) values, each axis sorted.

    Attributes:
        mu_noise: Noise means, in [mm].
        sigma_noise: Noise standard deviations, in [mm], each >= 0.
        n_components: Cluster counts K, integers >= 2.
    """

    mu_noise: tuple[float, ...]
    sigma_noise: tuple[float, ...]
    n_components: tuple[int, ...]

    def __post_init__(self) -> None:
        mu = _values(self.mu_noise, "mu_noise")
        sigma = _values(self.sigma_noise, "sigma_noise")
        if sigma[0] < 0:
            raise SearchSpaceError(
                f"sigma_noise is a standard deviation and must be >= 0 mm, got {sigma[0]}"
            )
        ks = _values(self.n_components, "n_components")
        if any(k != int(k) for k in ks) or ks[0] < 2:
            raise SearchSpaceError(
                f"n_components (K) must be integers >= 2 (ln 1 = 0 makes IBE degenerate), got {ks}"
            )
        object.__setattr__(self, "mu_noise", mu)
        object.__setattr__(self, "sigma_noise", sigma)
        object.__setattr__(self, "n_components", tuple(int(k) for k in ks))

    @cached_property
    def shape(self) -> tuple[int, int, int]:
        """(n_mu, n_sigma, n_k)."""
        return (len(self.mu_noise), len(self.sigma_noise), len(self.n_components))

    @cached_property
    def varying_axes(self) -> tuple[int, ...]:
        """The axes (0, 1, 2) with more than one value: those a search can move along."""
        return tuple(a for a, n in enumerate(self.shape) if n > 1)

    @cached_property
    def size(self) -> int:
        """Number of indices."""
        n_mu, n_sigma, n_k = self.shape
        return n_mu * n_sigma * n_k

    def flat(self, index: Index) -> int:
        """Flat position of an index (K varies fastest).

        Plain integer arithmetic: optimisers call this on every step.
        """
        self.check(index)
        _, n_sigma, n_k = self.shape
        return (int(index[0]) * n_sigma + int(index[1])) * n_k + int(index[2])

    def unflat(self, flat: int) -> Index:
        """Index of a flat position."""
        if not 0 <= flat < self.size:
            raise SearchSpaceError(f"flat index must be in [0, {self.size}), got {flat}")
        i, j, k = np.unravel_index(flat, self.shape)
        return (int(i), int(j), int(k))

    def check(self, index: Index) -> None:
        """Raise :class:`SearchSpaceError` if ``index`` is outside the grid."""
        n_mu, n_sigma, n_k = self.shape
        if len(index) != 3 or not (
            0 <= index[0] < n_mu and 0 <= index[1] < n_sigma and 0 <= index[2] < n_k
        ):
            raise SearchSpaceError(f"index {index!r} is outside the grid of shape {self.shape}")

    def params(self, index: Index) -> tuple[float, float, int]:
        """(mu_noise [mm], sigma_noise [mm], K) at an index."""
        self.check(index)
        return (self.mu_noise[index[0]], self.sigma_noise[index[1]], self.n_components[index[2]])

    def indices(self) -> Iterator[Index]:
        """All indices in flat order."""
        for flat in range(self.size):
            yield self.unflat(flat)

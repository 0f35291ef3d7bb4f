"""The Gaussian noise strategy of the paper (eq. 15-19).

Each coordinate of each demonstration point is shifted by an independent draw
r ~ N(mu_noise, sigma_noise). Drawing per axis lets a case put noise only in
task-relevant dimensions (paper §5.3(1)): a narrow passage along x wants no noise in y.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfd_sim.errors import InvalidInputError


@dataclass(frozen=True)
class NoiseStrategy:
    """How noise enriches a demonstration set.

    Attributes:
        copies: Noisy replicas per demonstration (>= 1). With ``copies=1`` and
            ``keep_original=False`` each point is replaced by its noisy copy, so the
            number of fitted points m is the same at every index and BIC stays comparable.
        keep_original: Also keep the noise-free points in the fitted data.
        axes: Which of (x, y, z) receive noise.
    """

    copies: int = 1
    keep_original: bool = False
    axes: tuple[bool, bool, bool] = (True, True, True)

    def __post_init__(self) -> None:
        if int(self.copies) != self.copies or self.copies < 1:
            raise InvalidInputError(f"copies must be a positive integer, got {self.copies!r}")
        if len(self.axes) != 3:
            raise InvalidInputError(f"axes must name 3 booleans (x, y, z), got {self.axes!r}")
        object.__setattr__(self, "axes", tuple(bool(a) for a in self.axes))

    def n_fitted_demos(self, n_demos: int) -> int:
        """How many demonstrations (original + replicas) the GMM is fitted on."""
        return n_demos * self.copies + (n_demos if self.keep_original else 0)

    def axis_mask(self, n_columns: int) -> np.ndarray:
        """1.0 for each position column that receives noise, else 0.0, shape (D,).

        Raises:
            InvalidInputError: axes other than all three for D != 3 position columns.
        """
        if n_columns == 3:
            return np.asarray(self.axes, dtype=np.float64)
        if all(self.axes):
            return np.ones(n_columns)
        raise InvalidInputError(
            f"noise axes {self.axes} name (x, y, z) but the demonstrations have {n_columns} "
            "position columns; leave the axes at their default (all) for D != 3"
        )

    def apply(
        self, positions_mm: np.ndarray, mu: float, sigma: float, rng: np.random.Generator
    ) -> np.ndarray:
        """Scatter demonstrations with Gaussian noise.

        Args:
            positions_mm: Noise-free demonstrations, shape (n, T, D), in [mm] (or the
                user's unit; D = 3 unless every axis is noised).
            mu: Mean of the noise mu_noise, in [mm].
            sigma: Standard deviation of the noise sigma_noise, in [mm] (>= 0).
            rng: Source of the draws.

        Returns:
            Noise-enhanced demonstrations, shape (n * copies [+ n], T, D), in [mm];
            axes without noise are copied unchanged.

        Raises:
            InvalidInputError: sigma negative or non-finite parameters.
        """
        if not (np.isfinite(mu) and np.isfinite(sigma)):
            raise InvalidInputError(f"mu_noise and sigma_noise must be finite, got {mu}, {sigma}")
        if sigma < 0:
            raise InvalidInputError(
                f"sigma_noise is a standard deviation and must be >= 0 mm, got {sigma}"
            )
        n, t_len, d = positions_mm.shape
        mask = self.axis_mask(d)
        # One standard normal draw per (replica, demo, point, axis); masked axes get zero
        # so that the draws for enabled axes do not depend on the mask.
        z = rng.standard_normal((self.copies, n, t_len, d))
        noisy = positions_mm[None] + (mu + sigma * z) * mask  # (copies, n, T, D)
        noisy = noisy.reshape(self.copies * n, t_len, d)
        if self.keep_original:
            noisy = np.concatenate([positions_mm, noisy], axis=0)
        return noisy

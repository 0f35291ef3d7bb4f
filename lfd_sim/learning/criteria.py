"""Selection criteria: BIC, Eudis (eq. 21), ln K * BIC, IBE (eq. 22) with sf (eq. 23).

All criteria are computed with positions in millimetres (``docs/DEFINITIONS.md``): BIC shifts
by m*D*ln(scale) under a change of unit and ln K * BIC is not invariant to that.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from lfd_sim.errors import InvalidInputError

CriterionName = Literal["bic", "eudis", "lnk-bic", "ibe"]
CRITERIA: tuple[str, ...] = ("bic", "eudis", "lnk-bic", "ibe")


def eudis(path: np.ndarray, demos: np.ndarray) -> float:
    """Summed Euclidean distance between a path and every demonstration (eq. 21).

    Args:
        path: Reproduced path, shape (T, 3), in [mm].
        demos: Noise-free demonstrations, shape (n, T, 3), in [mm].

    Returns:
        sum_i sum_j ||path_j - demo_ij||, in [mm].
    """
    if demos.ndim != 3 or path.shape != demos.shape[1:]:
        raise InvalidInputError(
            "path must have shape (T, 3) matching demos (n, T, 3); "
            f"got {path.shape} and {demos.shape}"
        )
    return float(np.linalg.norm(demos - path[None], axis=2).sum())


def scaling_factor(bics: np.ndarray, eudises: np.ndarray) -> float:
    """sf = std(BIC) / std(Eudis) over a set of evaluated indices (eq. 23).

    Raises:
        InvalidInputError: fewer than two values, or Eudis constant over the sample
            (sf would be infinite: evaluate a more varied sample).
    """
    bics = np.asarray(bics, dtype=np.float64)
    eudises = np.asarray(eudises, dtype=np.float64)
    finite = np.isfinite(bics) & np.isfinite(eudises)
    if finite.sum() < 2:
        raise InvalidInputError(
            "sf needs at least 2 evaluated indices with finite BIC and Eudis, "
            f"got {int(finite.sum())}"
        )
    s_bic, s_eud = np.std(bics[finite]), np.std(eudises[finite])
    if s_eud <= 0 or s_bic <= 0:
        raise InvalidInputError(
            f"sf = std(BIC)/std(Eudis) is undefined: std(BIC)={s_bic:.3g}, std(Eudis)={s_eud:.3g}; "
            "the sample of indices is too uniform, enlarge it or widen the search ranges"
        )
    return float(s_bic / s_eud)


def criterion_value(
    name: str, n_components: int, bic: float, eudis_mm: float, sf: float | None = None
) -> float:
    """Value of a named criterion (lower is better).

    Args:
        name: One of :data:`CRITERIA`.
        n_components: K (>= 2).
        bic: BIC of the fit, eq. 20.
        eudis_mm: Eudis of the reproduced path, eq. 21, in [mm].
        sf: Scaling factor, required for ``"ibe"``.
    """
    if name == "bic":
        return float(bic)
    if name == "eudis":
        return float(eudis_mm)
    if name == "lnk-bic":
        return float(np.log(n_components) * bic)
    if name == "ibe":
        if sf is None or not np.isfinite(sf) or sf <= 0:
            raise InvalidInputError(f"IBE needs a positive finite scaling factor sf, got {sf!r}")
        return float(np.log(n_components) * bic / sf + eudis_mm)
    raise InvalidInputError(f"unknown criterion {name!r}; valid criteria: {', '.join(CRITERIA)}")

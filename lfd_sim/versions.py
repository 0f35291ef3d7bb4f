"""The versions of the packages results depend on: recorded in every result and part of
every cache key, so a result or a cached fit is never mixed across installs."""

from __future__ import annotations

from functools import lru_cache
from importlib import metadata

PACKAGES = (
    "lfd-sim",
    "numpy",
    "scipy",
    "scikit-learn",
    "mujoco",
    "mink",
    "daqp",
    "dm-control",
    "movement-primitives",
    "toppra",
)


@lru_cache(maxsize=1)
def versions() -> dict[str, str]:
    """Versions of the packages results depend on (``"absent"`` where not installed)."""
    out = {}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "absent"
    return out

"""The numerical platform: one pinned before numpy loads, and the fingerprint of the one in use.

A cell's last bits depend on more than the package versions. Measured on one AMD EPYC
(Zen 5, AVX-512) machine, on case 2, seed 1 (``docs/DEFINITIONS.md``, "Platform"):

- OpenBLAS picks its kernels per CPU (``OPENBLAS_CORETYPE`` overrides it): the Haswell and
  the SkylakeX kernels give other last bits in the fits (and so in everything after them);
- numpy dispatches its loops (exp, log, einsum, ...) at run time to the widest SIMD level
  the CPU has: its AVX-512 level (``X86_V4``) and its AVX2 level (``X86_V3``) give other
  last bits too, the physics included (the demonstrator's arithmetic runs in numpy).

Either alone changes 38-44 fields of every cell there, and a search that reads the last
bits of a log-likelihood can then choose another index. With both the same, the cells
were bit-identical to those made on another machine.

So, unless told otherwise, :func:`pin` (called when :mod:`lfd_sim` is first imported)
fixes both to a level every x86-64 CPU with AVX2 and FMA runs (Intel since 2013, AMD
since 2017): OpenBLAS's Haswell kernel and numpy's dispatch capped at ``X86_V3``. It can
only do so before numpy is imported (both are read when their libraries load), so it
does nothing when numpy is already loaded, and the processes a sweep starts inherit the
pinned environment. ``LFD_SIM_NUMERICS=native`` leaves the platform as the machine
chooses it. Elsewhere (another architecture, a CPU without AVX2, a user's own BLAS) the
platform is what it is, and :func:`fingerprint` says which it was: results and baselines
carry it, and the gate compares cell by cell only between equal fingerprints.

This module imports nothing but the standard library at import time.
"""

from __future__ import annotations

import os
import platform
import sys
from importlib import metadata
from typing import Any

#: Set to ``"native"`` to leave the numerical platform as the machine chooses it.
SWITCH = "LFD_SIM_NUMERICS"
#: OpenBLAS's kernel for every x86-64 CPU with AVX2 and FMA.
PINNED_OPENBLAS_CORETYPE = "Haswell"
#: numpy's dispatch targets above AVX2. numpy >= 2.4 groups them by x86-64 level (``X86_V4``)
#: and AVX-512 generation; earlier releases name each feature.
NUMPY_ABOVE_AVX2 = ("X86_V4", "AVX512_ICL", "AVX512_SPR")
NUMPY_ABOVE_AVX2_BEFORE_2_4 = (
    "AVX512F",
    "AVX512CD",
    "AVX512_KNL",
    "AVX512_KNM",
    "AVX512_SKX",
    "AVX512_CLX",
    "AVX512_CNL",
    "AVX512_ICL",
    "AVX512_SPR",
)
#: The fingerprint's fields that decide a cell's bits (the rest describe the machine).
NUMERIC_FIELDS = ("machine", "numpy", "numpy_simd", "blas", "mujoco")

#: What :func:`pin` did in this process: ``"pinned"``, or why it did not.
_state = "not asked"


def _cpu_flags() -> set[str]:
    """The CPU's feature flags from ``/proc/cpuinfo`` (empty where there is none)."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("flags"):
                    return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return set()


def _numpy_groups_levels() -> bool:
    """Whether the installed numpy (read without importing it) names x86-64 levels."""
    try:
        major, minor = (int(p) for p in metadata.version("numpy").split(".")[:2])
    except (metadata.PackageNotFoundError, ValueError):
        return True
    return (major, minor) >= (2, 4)


def pin(environ: dict[str, str] | None = None) -> str:
    """Pin OpenBLAS's kernel and numpy's dispatch level (see the module docstring).

    Args:
        environ: The environment to set (``os.environ`` when None: then the result is
            also this process's :func:`pin_state`).

    Returns:
        What was done: ``"pinned"``, or the reason it was not (``"native: ..."``).
    """
    global _state
    env = os.environ if environ is None else environ
    if env.get(SWITCH, "").strip().lower() == "native":
        state = f"native: {SWITCH}=native"
    elif environ is None and "numpy" in sys.modules:
        # Too late for this process; setting the variables now would give the processes
        # it starts another platform than its own.
        state = "native: numpy was imported before lfd_sim"
    elif platform.machine().lower() not in ("x86_64", "amd64"):
        state = f"native: {platform.machine()} is not x86-64"
    elif not {"avx2", "fma"} <= (flags := _cpu_flags()):
        state = "native: the CPU has no AVX2 and FMA"
    else:
        env["OPENBLAS_CORETYPE"] = PINNED_OPENBLAS_CORETYPE
        if "avx512f" in flags:
            above = NUMPY_ABOVE_AVX2 if _numpy_groups_levels() else NUMPY_ABOVE_AVX2_BEFORE_2_4
            listed = env.get("NPY_DISABLE_CPU_FEATURES", "").replace(",", " ").split()
            wanted = [*listed, *(n for n in above if n not in listed)]
            env["NPY_DISABLE_CPU_FEATURES"] = " ".join(wanted)
        state = "pinned"
    if environ is None:  # only this process's own environment is its platform
        _state = state
    return state


def pin_state() -> str:
    """What :func:`pin` did in this process (``"pinned"`` or ``"native: why"``)."""
    return _state


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _version(name: str) -> str:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return "absent"


def fingerprint() -> dict[str, Any]:
    """The numerical platform of this process.

    Returns:
        ``machine`` (the architecture), ``numpy`` (its version), ``numpy_simd`` (the SIMD
        targets numpy dispatches to here, baseline first, then the dispatched ones the CPU
        has), ``blas`` (each BLAS library loaded by numpy and scipy: its name, version and
        kernel architecture, from threadpoolctl), ``mujoco`` (its version), and, describing
        rather than deciding, ``cpu`` (the model name) and ``pin`` (:func:`pin_state`).
    """
    import numpy as np  # noqa: F401  (loads numpy's BLAS)
    import scipy.linalg  # noqa: F401  (loads scipy's own BLAS)
    import threadpoolctl
    from numpy._core import _multiarray_umath as umath  # type: ignore[attr-defined]

    features = getattr(umath, "__cpu_features__", {})
    simd = [
        *getattr(umath, "__cpu_baseline__", []),
        *(t for t in getattr(umath, "__cpu_dispatch__", []) if features.get(t)),
    ]
    blas = sorted(
        (
            {
                "library": str(info.get("internal_api")),
                "version": str(info.get("version")),
                "architecture": str(info.get("architecture")),
                "prefix": str(info.get("prefix")),
            }
            for info in threadpoolctl.threadpool_info()
            if info.get("user_api") == "blas"
        ),
        key=lambda b: (b["prefix"], b["version"]),
    )
    return {
        "machine": platform.machine(),
        "numpy": _version("numpy"),
        "numpy_simd": simd,
        "blas": blas,
        "mujoco": _version("mujoco"),
        "cpu": _cpu_model(),
        "pin": pin_state(),
    }


def numeric_part(fp: dict[str, Any]) -> dict[str, Any]:
    """The fields of a fingerprint that decide a cell's bits."""
    return {k: fp.get(k) for k in NUMERIC_FIELDS}


def same_numerics(a: dict[str, Any] | None, b: dict[str, Any] | None) -> bool:
    """Whether two fingerprints name the same numerical platform (unknown is never equal)."""
    return a is not None and b is not None and numeric_part(a) == numeric_part(b)


def describe(fp: dict[str, Any] | None) -> str:
    """One line naming a platform, e.g. ``x86_64, numpy 2.4.6 X86_V3, OpenBLAS Haswell``."""
    if fp is None:
        return "unknown (not recorded)"
    simd = fp.get("numpy_simd") or ["?"]
    kernels = sorted({f"{b['library']} {b['architecture']}" for b in fp.get("blas", [])})
    return (
        f"{fp.get('machine')}, numpy {fp.get('numpy')} {simd[-1]}, "
        f"{', '.join(kernels) or 'no BLAS'}, mujoco {fp.get('mujoco')} ({fp.get('cpu')})"
    )


def pinned_environment() -> dict[str, str]:
    """The variables :func:`pin` sets on this machine (empty where it would not pin), for a
    process that cannot import :mod:`lfd_sim` before numpy: a ``dask worker``, say."""
    env = {SWITCH: os.environ[SWITCH]} if SWITCH in os.environ else {}
    pin(env)
    return {k: v for k, v in env.items() if k != SWITCH}

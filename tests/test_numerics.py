"""The pinned numerical platform and its fingerprint (lfd_sim.numerics)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from lfd_sim import numerics

AVX512_FLAGS = {"avx", "avx2", "fma", "avx512f", "avx512dq"}


def _pin(monkeypatch, flags: set[str], machine: str = "x86_64", env: dict | None = None):
    monkeypatch.setattr(numerics, "_state", numerics._state)  # this process's, restored
    monkeypatch.setattr(numerics, "_cpu_flags", lambda: flags)
    monkeypatch.setattr(numerics.platform, "machine", lambda: machine)
    environ = dict(env or {})
    return numerics.pin(environ), environ


def test_an_avx512_cpu_is_pinned_to_the_avx2_level(monkeypatch):
    state, env = _pin(monkeypatch, AVX512_FLAGS)
    assert state == "pinned"
    assert env["OPENBLAS_CORETYPE"] == numerics.PINNED_OPENBLAS_CORETYPE
    assert set(numerics.NUMPY_ABOVE_AVX2) <= set(env["NPY_DISABLE_CPU_FEATURES"].split())


def test_an_avx2_cpu_keeps_numpys_dispatch_and_a_users_list_is_kept(monkeypatch):
    state, env = _pin(monkeypatch, {"avx", "avx2", "fma"})
    assert state == "pinned" and "NPY_DISABLE_CPU_FEATURES" not in env
    state, env = _pin(
        monkeypatch, AVX512_FLAGS, env={"NPY_DISABLE_CPU_FEATURES": "AVX512_SPR,F16C"}
    )
    listed = env["NPY_DISABLE_CPU_FEATURES"].split()
    assert listed[:2] == ["AVX512_SPR", "F16C"] and listed.count("AVX512_SPR") == 1


@pytest.mark.parametrize(
    ("flags", "machine", "env", "why"),
    [
        (AVX512_FLAGS, "x86_64", {"LFD_SIM_NUMERICS": "native"}, "LFD_SIM_NUMERICS=native"),
        (AVX512_FLAGS, "aarch64", {}, "aarch64 is not x86-64"),
        ({"avx", "sse4_2"}, "x86_64", {}, "no AVX2 and FMA"),
    ],
)
def test_where_the_pin_cannot_hold_the_platform_is_left_alone(
    monkeypatch, flags, machine, env, why
):
    state, out = _pin(monkeypatch, flags, machine, env)
    assert state.startswith("native:") and why in state
    assert "OPENBLAS_CORETYPE" not in out and "NPY_DISABLE_CPU_FEATURES" not in out


def _fingerprint_in_a_fresh_process(**env: str) -> dict:
    code = (
        "import json, lfd_sim; from lfd_sim.numerics import fingerprint; "
        "print(json.dumps(fingerprint()))"
    )
    clean = {k: v for k, v in os.environ.items() if k not in ("LFD_SIM_NUMERICS",)}
    out = subprocess.run(
        [sys.executable, "-c", code],
        env={**clean, **env},
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(out.stdout)


@pytest.mark.skipif(
    not {"avx2", "fma"} <= numerics._cpu_flags(), reason="the pin needs an x86-64 CPU with AVX2"
)
def test_a_fresh_process_runs_the_pinned_platform_and_native_unpins_it():
    pinned = _fingerprint_in_a_fresh_process()
    assert pinned["pin"] == "pinned"
    assert {b["architecture"] for b in pinned["blas"]} == {numerics.PINNED_OPENBLAS_CORETYPE}
    assert not set(pinned["numpy_simd"]) & set(numerics.NUMPY_ABOVE_AVX2)
    # Another kernel, asked for by the user: the fingerprint tells the platforms apart.
    other = _fingerprint_in_a_fresh_process(
        LFD_SIM_NUMERICS="native", OPENBLAS_CORETYPE="Sandybridge"
    )
    assert other["pin"] == "native: LFD_SIM_NUMERICS=native"
    assert {b["architecture"] for b in other["blas"]} == {"Sandybridge"}
    assert not numerics.same_numerics(pinned, other)
    assert numerics.same_numerics(pinned, {**pinned, "cpu": "another model", "pin": "x"})


def test_a_process_that_loaded_numpy_first_is_not_pinned(monkeypatch):
    # numpy is loaded in this process by now, so pinning again would give the processes
    # it starts another platform than its own: the environment is left alone.
    monkeypatch.setattr(numerics, "_state", numerics._state)
    monkeypatch.delenv("LFD_SIM_NUMERICS", raising=False)
    assert "numpy" in sys.modules
    environ_before = dict(os.environ)
    assert numerics.pin() == "native: numpy was imported before lfd_sim"
    assert dict(os.environ) == environ_before


def test_this_test_process_was_pinned_before_numpy_loaded():
    # conftest imports lfd_sim first: the suite's own cells run on the pinned platform,
    # as the CLI's and the workers' do.
    if (
        os.environ.get("LFD_SIM_NUMERICS") == "native"
        or not {"avx2", "fma"} <= numerics._cpu_flags()
    ):
        pytest.skip("the platform is native here, on purpose or by the CPU")
    assert numerics.pin_state() == "pinned"


def test_a_fingerprint_names_what_decides_the_bits():
    fp = numerics.fingerprint()
    assert set(numerics.NUMERIC_FIELDS) <= set(fp)
    assert fp["blas"] and all(b["library"] and b["architecture"] for b in fp["blas"])
    assert fp["numpy_simd"], "numpy reports its baseline at least"
    assert "numpy" in numerics.describe(fp) and numerics.describe(None).startswith("unknown")
    assert not numerics.same_numerics(fp, None)

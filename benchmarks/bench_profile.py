"""Where one group's time goes: stage by stage, then function by function.

Run: ``lfd-sim perf profile`` (writes ``OUT/profile.json`` and prints a table). One
(case, seed) group of every method runs twice in this process, on one BLAS/OpenMP thread
(as a sweep worker does), after a warm-up group that pays for imports and compilation:
once timed (the runner's own stage timings and this process's CPU time), once under
cProfile. The profile's own overhead inflates Python-heavy code (the IK, the search)
more than compiled code (MuJoCo, BLAS), so the shares are a map, the timed run the scale.
"""

from __future__ import annotations

import cProfile
import pstats
import time

from lfd_sim.bench import METHODS, run_group
from lfd_sim.learning import single_threaded
from lfd_sim.sim import load_case

#: Function buckets: a bucket takes every profiled function whose "file:line(name)"
#: contains one of its markers (first match wins, in this order).
BUCKETS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("K-means", ("mixture/kmeans.py",)),
    ("EM", ("mixture/_em.py", "mixture/gmm.py")),
    ("GMR", ("mixture/gmr.py",)),
    ("search (SA-RL, criteria)", ("search/optimisers", "search/criteria", "search/evaluator")),
    ("MuJoCo steps", ("mj_step",)),
    ("contact watch", ("_watch_contacts",)),
    ("IK (mink, daqp)", ("sim/tracker.py", "/mink/", "daqp", "qpsolvers", "mj_kinematics")),
    ("TOPP-RA", ("/toppra/", "sim/timing.py")),
    ("episode bookkeeping", ("sim/episode.py", "sim/physics.py")),
    ("demonstrator", ("sim/demonstrator.py", "data/synthetic.py")),
    ("gmr package (gmr-bic)", ("/gmr/", "baselines/gmr_bic.py")),
    (
        "movement_primitives (dmp, promp)",
        ("/movement_primitives/", "baselines/dmp.py", "baselines/promp.py"),
    ),
)


def _is_helper(key: tuple[str, int, str]) -> bool:
    """A function whose time belongs to whoever called it."""
    return key[0] == "~" or any(p in key[0] for p in ("/numpy/", "/scipy/", "/threadpoolctl"))


def _bucket(key: tuple[str, int, str]) -> str:
    label = f"{key[0]}:{key[1]}({key[2]})"
    for name, markers in BUCKETS:
        if any(m in label for m in markers):
            return name
    return "other"


def main(quick: bool = False, case_id: str = "case2_obstacles", seed: int = 1) -> dict:
    case = load_case(case_id)
    methods = list(METHODS.values())
    with single_threaded():
        run_group(case, 0, methods)  # warm-up: imports, the compiled cell, first calls
        cpu0, wall0 = time.process_time(), time.perf_counter()
        results = run_group(case, seed, methods)
        cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
        profiler = cProfile.Profile()
        profiler.runcall(run_group, case, seed, methods)
    first = results[0].timings
    stages = {
        "demos_s": first.get("demos_s", 0.0),
        "learning_s": sum(r.timings.get("learning_s", 0.0) for r in results),
        "pick_s": first.get("pick_s", 0.0),
        "place_s": sum(r.timings.get("place_s", 0.0) for r in results),
    }
    stats = pstats.Stats(profiler)
    table = stats.stats  # type: ignore[attr-defined]
    buckets: dict[str, float] = {}

    def charge(key: tuple[str, int, str], amount: float, depth: int = 0) -> None:
        """Charge time to key's bucket; a helper's (a builtin, numpy's or scipy's Python
        functions) goes up to its callers' buckets in proportion to the time under each."""
        name = _bucket(key)
        callers = table.get(key, (0, 0, 0, 0, {}))[4]
        if name == "other" and _is_helper(key) and callers and depth < 8:
            under = {c: v[2] for c, v in callers.items()}
            share = sum(under.values())
            if share > 0:
                for caller, tt in under.items():
                    charge(caller, amount * tt / share, depth + 1)
                return
        buckets[name] = buckets.get(name, 0.0) + amount

    total = 0.0
    for key, (_, _, tottime, _, _) in table.items():
        total += tottime
        charge(key, tottime)
    shares = {k: v / total for k, v in sorted(buckets.items(), key=lambda kv: -kv[1])}
    head = f"group {case_id} seed {seed}, {len(methods)} methods"
    print(f"{head}: {wall:.2f} s wall, {cpu:.2f} s CPU")
    for name, value in stages.items():
        print(f"  {name:<12} {value:6.2f} s  {value / wall:5.1%}")
    print("profiled (tottime shares):")
    for name, share in shares.items():
        print(f"  {name:<26} {share:5.1%}")
    return {
        "case": case_id,
        "seed": seed,
        "methods": [m.name for m in methods],
        "group_wall_s": wall,
        "group_cpu_s": cpu,
        **stages,
        "profile_shares": shares,
    }

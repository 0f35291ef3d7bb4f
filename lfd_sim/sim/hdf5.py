"""Demonstrations as a robomimic-style HDF5 file (h5py), next to the default ``.npz``.

Layout (robomimic's dataset convention: one group per demonstration under ``data``):

```
data                      attrs: total, env_args (JSON), case, case_hash, seed,
                                 n_points, rejected, versions (JSON), model_xml
data/demo_<i>             attrs: num_samples, duration_s
data/demo_<i>/obs/eef_pos      (N_i, 3) recorded tcp positions [m]
data/demo_<i>/obs/time         (N_i,)   timestamps [s]
data/demo_<i>/actions          (N_i, 3) the hand's commanded tcp positions [m]
data/demo_<i>/states           (N_i, S) MuJoCo's state after each sample's control step
                                        (mj_getState, spec attrs state_spec)
data/demo_<i>/obs/ctrl         (N_i, nu) the actuator controls applied at each sample
data/demo_<i>/resampled        (T, 3)   the demo resampled to T points evenly in time [m]
```

``model_xml`` is the cell's whole MJCF, so the file says what scene made it. A state
replays: compile ``model_xml``, ``mj_setState(model, data, states[k - 1], spec)``, set
``data.ctrl = obs/ctrl[k]``, call ``mj_step`` ``physics_steps_per_sample`` times, and
``mj_getState`` equals ``states[k]`` bit for bit. Demonstrations recorded without
states (``record_states=False``) have no ``states`` or ``obs/ctrl``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning.data.demos import DemonstrationSet
from lfd_sim.sim.demonstrator import STATE_SPEC_NAME, Demonstrations


def _h5py() -> Any:  # the h5py module, imported on demand
    try:
        import h5py
    except ImportError:
        raise InvalidInputError(
            "HDF5 export needs h5py: pip install 'lfd-sim[hdf5]' (or pip install h5py)"
        ) from None
    return h5py


def save_hdf5(
    recorded: Demonstrations,
    path: str | Path,
    *,
    model_xml: str,
    case_hash: str = "",
    physics_steps_per_sample: int = 0,
) -> Path:
    """Write ``recorded`` to ``path`` (suffix ``.hdf5``); return the path written.

    Args:
        recorded: The demonstrations (with their MuJoCo states, if recorded).
        path: The file.
        model_xml: The cell's MJCF.
        case_hash: The case's content hash.
        physics_steps_per_sample: ``mj_step`` calls between two samples, for replaying
            states (:func:`~lfd_sim.sim.demonstrator.physics_steps_per_sample`).

    Raises:
        InvalidInputError: h5py is missing, the file cannot be written, or states come
            without the steps per sample that replay them.
    """
    if recorded.states is not None and physics_steps_per_sample < 1:
        raise InvalidInputError("states need physics_steps_per_sample >= 1 to be replayable")
    h5py = _h5py()
    path = Path(path).with_suffix(".hdf5")
    meta = recorded.metadata
    tmp = path.with_name(path.name + ".tmp")
    try:
        with h5py.File(tmp, "w") as f:
            data = f.create_group("data")
            data.attrs["total"] = int(sum(len(r) for r in recorded.raw))
            data.attrs["env_args"] = json.dumps(
                {"env_name": f"lfd-sim/{meta.get('case', '')}", "type": "lfd-sim", "env_kwargs": {}}
            )
            data.attrs["case"] = str(meta.get("case", ""))
            data.attrs["case_hash"] = case_hash
            data.attrs["seed"] = json.dumps(meta.get("seed"))
            data.attrs["n_points"] = int(recorded.demos.n_points)
            data.attrs["rejected"] = int(recorded.rejected)
            data.attrs["versions"] = json.dumps(meta.get("versions", {}))
            data.attrs["metadata"] = json.dumps(meta)
            data.attrs["model_xml"] = model_xml
            if recorded.states is not None:
                data.attrs["state_spec"] = STATE_SPEC_NAME
                data.attrs["physics_steps_per_sample"] = int(physics_steps_per_sample)
            for i, (raw, times, hand) in enumerate(
                zip(recorded.raw, recorded.times, recorded.hands, strict=True)
            ):
                demo = data.create_group(f"demo_{i}")
                demo.attrs["num_samples"] = int(len(raw))
                demo.attrs["duration_s"] = float(recorded.demos.durations[i])
                demo.create_dataset("obs/eef_pos", data=raw)
                demo.create_dataset("obs/time", data=times)
                demo.create_dataset("actions", data=hand)
                if recorded.states is not None and recorded.ctrls is not None:
                    demo.create_dataset("states", data=recorded.states[i])
                    demo.create_dataset("obs/ctrl", data=recorded.ctrls[i])
                demo.create_dataset("resampled", data=recorded.demos.positions[i])
        tmp.replace(path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise InvalidInputError(f"cannot write demonstrations to {path}: {exc}") from None
    return path


def load_hdf5(path: str | Path) -> Demonstrations:
    """Read what :func:`save_hdf5` wrote.

    Raises:
        InvalidInputError: h5py is missing, or the file is unreadable or not of this layout.
    """
    h5py = _h5py()
    try:
        with h5py.File(Path(path), "r") as f:
            data = f["data"]
            names = sorted((k for k in data if k.startswith("demo_")), key=lambda k: int(k[5:]))
            raw = tuple(np.asarray(data[k]["obs/eef_pos"]) for k in names)
            times = tuple(np.asarray(data[k]["obs/time"]) for k in names)
            hands = tuple(np.asarray(data[k]["actions"]) for k in names)
            resampled = np.stack([np.asarray(data[k]["resampled"]) for k in names])
            durations = np.array([float(data[k].attrs["duration_s"]) for k in names])
            meta = json.loads(data.attrs["metadata"])
            rejected = int(data.attrs["rejected"])
            has_states = all("states" in data[k] for k in names)
            states = tuple(np.asarray(data[k]["states"]) for k in names) if has_states else None
            ctrls = tuple(np.asarray(data[k]["obs/ctrl"]) for k in names) if has_states else None
    except (OSError, KeyError, ValueError) as exc:
        raise InvalidInputError(f"cannot read demonstrations from {path}: {exc}") from None
    return Demonstrations(
        DemonstrationSet(resampled, durations),
        raw,
        times,
        hands,
        rejected,
        meta,
        states=states,
        ctrls=ctrls,
    )

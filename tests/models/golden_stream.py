"""A recorded push stream and the outputs the models produced on it (regression fixture: a
change of the models' arithmetic shows as a changed prediction or node count).

``data/golden_stream.npz`` holds world states simulated on the physics core (full precision):
learning-curve fold 0, its first two training runs and three test runs (§5.2.4), and
two-object fold 0 (§5.2.5), two training runs and two test runs. ``data/golden_outputs.npz``
holds, for gating / interaction x thesis / default, the node counts after training and every
open-loop predicted frame (§5.2.1: x, y, yaw, vx, vy, wz of every object) of every test run,
and the same for the online variant (§5.2.4: learning while it predicts) on the first test
run — except the parts listed in ``KERNEL_DEPENDENT``, which no stored value can pin down.

    python tests/models/golden_stream.py record   # simulate the stream anew (needs PyBullet)
    python tests/models/golden_stream.py outputs  # write the outputs of the current models
    python tests/models/golden_stream.py outputs interaction/default  # only these models'
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
from pushlearn_models.core.config import preset
from pushlearn_models.core.registry import create_model
from pushlearn_models.core.state import Action, ObjectState, WorldState
from pushlearn_models.evaluation import protocol
from pushlearn_models.evaluation.offline import RecordedRun, predict_open_loop, train

DATA = Path(__file__).parent / "data"
STREAM = DATA / "golden_stream.npz"
OUTPUTS = DATA / "golden_outputs.npz"
MODELS = tuple((kind, name) for kind in ("gating", "interaction")
               for name in ("thesis", "default"))
_MOTION = ("x", "y", "yaw", "vx", "vy", "wz")
# |got - want| <= RTOL * max(1, |want|) for every predicted value (m, rad, m/s, rad/s). The
# same stream gives predictions that differ by up to 3e-14 relative between OpenBLAS kernel
# sets (FMA kernels such as Haswell and SkylakeX vs SSE ones such as Sandybridge, Nehalem,
# Prescott: the dot products behind numpy's ``@`` and ``linalg.norm`` sum in another order);
# 1e-9 is 30,000 times that and still a nanometre, far below anything that matters, while a
# relative change of 1e-6 in one learning rate moves predictions by far more (tested).
RTOL = 1e-9
# Parts of the fixture that depend on the BLAS kernel, measured with OPENBLAS_CORETYPE on one
# CPU (Haswell vs Sandybridge / Nehalem / Prescott): a discrete decision is taken on an exact
# tie that only rounding breaks, so a last-bit difference becomes another model. The thesis
# presets observe poses rounded to 1 mm, so two AITM nodes are often exactly equidistant
# from a sample; the nearest is ranked by |w|^2 - 2 w.x (a BLAS matrix-vector product) and
# the winner that learns is whichever rounds lower (gating/thesis: another gate node from
# the 167th training frame on, 8 vs 7 gate nodes; two objects 38 vs 36 predictor nodes;
# interaction/thesis: 22 vs 21 AC nodes, predictions within 2e-15). In the interaction model
# ``finalize`` keeps the state that moves an object most (a norm, BLAS), where two states
# predict nearly the same motion: interaction/default two-object test run 0 jumps by 3e-4 m
# at frame 54 after agreeing to 2e-15. These parts are checked for determinism only.
KERNEL_DEPENDENT = {
    "gating/thesis/learning_curve": {"node_counts", "open_loop0", "open_loop1", "open_loop2"},
    "gating/thesis/two_objects": {"node_counts"},
    "interaction/thesis/learning_curve": {"node_counts"},
    "interaction/default/two_objects": {"open_loop0"},
}


def _plans() -> list[list[protocol.RunSpec]]:
    curve = protocol.learning_curve_plan(0)
    curve_train = [s for s in curve if s.role == protocol.TRAIN][:2]
    curve_test = [s for s in curve if s.role == protocol.TEST]
    curve_test = [curve_test[i] for i in (3, 10, 16)]  # -0.245, 0.0, 0.21 m
    two = protocol.two_object_plan(0)
    two_train = [s for s in two if s.role == protocol.TRAIN][:2]
    two_test = [s for s in two if s.role == protocol.TEST]
    return [curve_train + curve_test, two_train + [two_test[4], two_test[12]]]


def record() -> None:
    """Simulate the stream and store it."""
    from pushlearn_models.evaluation.inprocess import simulate_plan

    arrays, specs = {}, []
    for plan in _plans():
        for run in simulate_plan(plan):
            i = len(specs)
            specs.append({"spec": run.spec.to_json(),
                          "objects": [[o.name, o.id, o.shape, list(o.scale), o.is_static]
                                      for o in run.worlds[0].objects]})
            arrays[f"motion{i}"] = np.array([[[getattr(o, f) for f in _MOTION]
                                              for o in w.objects] for w in run.worlds])
            arrays[f"clock{i}"] = np.array([(w.frame, w.run, w.time) for w in run.worlds])
            arrays[f"action{i}"] = np.array([(a.vx, a.vy, a.cmd) for a in run.actions])
    DATA.mkdir(exist_ok=True)
    np.savez_compressed(STREAM, specs=json.dumps(specs), **arrays)


def load_stream() -> list[RecordedRun]:
    with np.load(STREAM) as data:
        runs = []
        for i, entry in enumerate(json.loads(str(data["specs"]))):
            spec = protocol.RunSpec.from_json(entry["spec"])
            statics = entry["objects"]
            worlds = tuple(
                WorldState(frame=int(frame), run=int(run_id), time=float(time), objects=tuple(
                    ObjectState(name, oid, shape, tuple(scale), *map(float, values),
                                is_static=is_static)
                    for (name, oid, shape, scale, is_static), values in zip(statics, motion,
                                                                            strict=True)))
                for motion, (frame, run_id, time) in zip(data[f"motion{i}"], data[f"clock{i}"],
                                                         strict=True))
            actions = tuple(Action(float(vx), float(vy), int(cmd))
                            for vx, vy, cmd in data[f"action{i}"])
            runs.append(RecordedRun(spec=spec, worlds=worlds, actions=actions))
    return runs


def _motion(world: WorldState) -> np.ndarray:
    return np.array([[getattr(o, f) for f in _MOTION] for o in world.objects])


def _rollout(model, run: RecordedRun, learn: bool) -> np.ndarray:
    """Every predicted frame of ``predict_open_loop``: (frames, objects, x y yaw vx vy wz)."""
    frames = []
    original = model.predict

    def recording(world, action):
        frames.append(original(world, action))
        return frames[-1]

    model.predict = recording
    predict_open_loop(model, run, learn=learn)
    del model.predict
    return np.array([_motion(w) for w in frames])


def model_outputs(runs: list[RecordedRun], models=MODELS,
                  configure: Callable | None = None) -> dict[str, dict]:
    """``{"kind/preset/experiment": {part: value}}`` with the parts ``node_counts``,
    ``open_loop0`` ... (predicted frames of each test run), ``online`` (the online variant on
    the first test run) and ``online_node_counts``; ``configure`` maps each preset's config
    to the one used (a perturbed learner)."""
    experiments: dict[str, list[RecordedRun]] = {}
    for run in runs:
        experiments.setdefault(run.spec.experiment, []).append(run)
    outputs = {}
    for kind, name in models:
        config = preset(name) if configure is None else configure(preset(name))
        for experiment, stream in experiments.items():
            model = create_model(kind, config)
            for run in stream:
                if run.spec.role == protocol.TRAIN:
                    train(model, run)
            tests = [r for r in stream if r.spec.role == protocol.TEST]
            entry = {"node_counts": model.node_counts()}
            for i, test in enumerate(tests):
                entry[f"open_loop{i}"] = _rollout(model, test, learn=False)
            online = create_model(kind, config)
            entry["online"] = _rollout(online, tests[0], learn=True)
            entry["online_node_counts"] = online.node_counts()
            outputs[f"{kind}/{name}/{experiment}"] = entry
    return outputs


def save_outputs(outputs: dict[str, dict], path: Path = OUTPUTS) -> None:
    """The parts not in KERNEL_DEPENDENT: node counts as JSON, predictions as arrays."""
    counts, arrays = {}, {}
    for key, entry in outputs.items():
        for part, value in entry.items():
            if part in KERNEL_DEPENDENT.get(key, ()):
                continue
            if isinstance(value, dict):
                counts.setdefault(key, {})[part] = value
            else:
                arrays[f"{key}/{part}"] = value
    np.savez_compressed(path, node_counts=json.dumps(counts, sort_keys=True), **arrays)


def load_outputs(path: Path = OUTPUTS) -> dict[str, dict]:
    with np.load(path) as data:
        outputs = {key: dict(parts) for key, parts in json.loads(str(data["node_counts"])).items()}
        for name in data.files:
            if name != "node_counts":
                key, part = name.rsplit("/", 1)
                outputs.setdefault(key, {})[part] = data[name]
    return outputs


def mismatches(got: dict, want: dict) -> list[str]:
    """Every stored part of one entry that ``got`` does not reproduce: node counts exactly,
    predictions within RTOL (see there)."""
    found = []
    for part, expected in want.items():
        value = got[part]
        if isinstance(expected, dict):
            if value != expected:
                found.append(f"{part}: {value} != {expected}")
        elif value.shape != expected.shape:
            found.append(f"{part}: shape {value.shape} != {expected.shape}")
        else:
            excess = np.abs(value - expected) - RTOL * np.maximum(1.0, np.abs(expected))
            if (excess > 0).any():
                frame, obj, field = np.unravel_index(excess.argmax(), excess.shape)
                found.append(f"{part}: {(excess > 0).sum()} values off, e.g. frame {frame} "
                             f"object {obj} {_MOTION[field]} {value[frame, obj, field]!r} != "
                             f"{expected[frame, obj, field]!r}")
    return found


if __name__ == "__main__":
    if sys.argv[1:] == ["record"]:
        record()
    elif sys.argv[1:] == ["outputs"]:
        save_outputs(model_outputs(load_stream()))
    elif sys.argv[1:2] == ["outputs"] and all(a in {f"{k}/{n}" for k, n in MODELS}
                                             for a in sys.argv[2:]):
        # the named models' outputs anew, every other model's stored ones kept as they are
        chosen = tuple(m for m in MODELS if f"{m[0]}/{m[1]}" in sys.argv[2:])
        stored = load_outputs()
        stored.update(model_outputs(load_stream(), models=chosen))
        save_outputs(stored)
    else:
        sys.exit(__doc__)

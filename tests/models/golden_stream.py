"""A recorded push stream and the exact outputs the models produced on it (regression
fixture: any change of the models' arithmetic shows as a changed bit).

``data/golden_stream.npz`` holds world states simulated on the physics core (full precision):
learning-curve fold 0, its first two training runs and three test runs (§5.2.4), and
two-object fold 0 (§5.2.5), two training runs and two test runs. ``data/golden_outputs.json``
holds, for gating / interaction x thesis / default, the node counts after training, a
SHA-256 over every open-loop predicted frame (§5.2.1) of every test run and the exact final
poses (``float.hex``), and the same for the online variant (§5.2.4: learning while it
predicts) on the first test run.

    python tests/models/golden_stream.py record   # simulate the stream anew (needs PyBullet)
    python tests/models/golden_stream.py outputs  # write the outputs of the current models
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import numpy as np
from pushlearn_models.core.config import preset
from pushlearn_models.core.registry import create_model
from pushlearn_models.core.state import Action, ObjectState, WorldState
from pushlearn_models.evaluation import protocol
from pushlearn_models.evaluation.offline import RecordedRun, predict_open_loop, train

DATA = Path(__file__).parent / "data"
STREAM = DATA / "golden_stream.npz"
OUTPUTS = DATA / "golden_outputs.json"
MODELS = tuple((kind, name) for kind in ("gating", "interaction")
               for name in ("thesis", "default"))
_MOTION = ("x", "y", "yaw", "vx", "vy", "wz")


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


def _rollout(model, run: RecordedRun, learn: bool) -> dict:
    """Every predicted frame of ``predict_open_loop`` (digest) and the final poses."""
    frames = []
    original = model.predict

    def recording(world, action):
        frames.append(original(world, action))
        return frames[-1]

    model.predict = recording
    end = predict_open_loop(model, run, learn=learn)
    del model.predict
    digest = hashlib.sha256(b"".join(_motion(w).tobytes() for w in frames)).hexdigest()
    return {"frames_sha256": digest,
            "end": [[float(v).hex() for v in row] for row in _motion(end).tolist()]}


def model_outputs(runs: list[RecordedRun]) -> dict:
    """The outputs of every model (see the module docstring)."""
    experiments: dict[str, list[RecordedRun]] = {}
    for run in runs:
        experiments.setdefault(run.spec.experiment, []).append(run)
    outputs = {}
    for kind, name in MODELS:
        for experiment, stream in experiments.items():
            model = create_model(kind, preset(name))
            for run in stream:
                if run.spec.role == protocol.TRAIN:
                    train(model, run)
            tests = [r for r in stream if r.spec.role == protocol.TEST]
            entry = {"node_counts": model.node_counts(),
                     "open_loop": [_rollout(model, r, learn=False) for r in tests]}
            online = create_model(kind, preset(name))
            entry["online"] = _rollout(online, tests[0], learn=True)
            entry["online_node_counts"] = online.node_counts()
            outputs[f"{kind}/{name}/{experiment}"] = entry
    return outputs


if __name__ == "__main__":
    if sys.argv[1:] == ["record"]:
        record()
    elif sys.argv[1:] == ["outputs"]:
        OUTPUTS.write_text(json.dumps(model_outputs(load_stream()), indent=1) + "\n")
    else:
        sys.exit(__doc__)

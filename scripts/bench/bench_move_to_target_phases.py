#!/usr/bin/env python3
"""Where the frames of move-to-target go: frames per planner phase and inverse-model dimension.

Runs the §5.3 task in process (8 training runs, then one target from the origin, at most
3000 frames; ``evaluate --simulate move_to_target`` runs the same) and records the phase of
every frame (``move_to_target.plan_step``: explore, circle, straight, approach, push) with
the change dimension the inverse model pursued. Prints per target: frames, reached, frames
per phase, phase switches, frames per (dimension, phase), and the frame at which the error
norm first fell below 0.1 / 0.05 / 0.02.

    source scripts/env.sh && python scripts/bench/bench_move_to_target_phases.py \\
        [--models gating/default,interaction/default] [--targets 0,1,2,3] [--jitter-reps 0]
"""

from __future__ import annotations

import argparse
import itertools
import math
from collections import Counter

from pushlearn_models.core import move_to_target
from pushlearn_models.evaluation import inprocess, protocol
from pushlearn_models.evaluation.offline import ModelSpec

PHASES = (move_to_target.EXPLORE, move_to_target.CIRCLE, move_to_target.STRAIGHT,
          move_to_target.APPROACH, move_to_target.PUSH)


class PhaseRecorder:
    """Wraps ``move_to_target.plan_step`` (which ``plan_action`` calls) and the model
    factory of a spec, and records (phase, pursued dimension) per planned frame."""

    def __init__(self):
        self.frames: list[tuple[str, int | None]] = []
        self.model = None
        self._plan_step = move_to_target.plan_step

    def plan_step(self, *args, **kwargs):
        phase, action = self._plan_step(*args, **kwargs)
        inverse = self.model._inverse
        if isinstance(inverse, dict):   # the gating model: one AIM per object group
            inverse = next(iter(inverse.values()))
        sticky = inverse._sticky
        self.frames.append((phase, None if sticky is None else sticky[0]))
        return phase, action

    def run(self, spec: ModelSpec, plan):
        self.frames.clear()
        recorder = self

        class Recorded(ModelSpec):
            def create(self):
                recorder.model = spec.create()
                return recorder.model

        move_to_target.plan_step = self.plan_step
        try:
            return inprocess.move_to_target(Recorded(spec.kind, spec.preset), plan,
                                            seed=plan[-1].fold)
        finally:
            move_to_target.plan_step = self._plan_step


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--models", default="gating/default,interaction/default")
    parser.add_argument("--targets", default="0,1,2,3")
    parser.add_argument("--jitter-reps", type=int, default=0,
                        help="jittered repetitions per target (0: the exact start only)")
    args = parser.parse_args()
    recorder = PhaseRecorder()
    for label in args.models.split(","):
        kind, preset = label.split("/")
        spec = ModelSpec(kind, preset)
        frames = []
        for target in (int(t) for t in args.targets.split(",")):
            reps = range(args.jitter_reps) if args.jitter_reps else [0]
            jitter = protocol.TARGET_JITTER if args.jitter_reps else 0.0
            for rep in reps:
                outcome = recorder.run(spec, protocol.move_to_target_plan(target, rep,
                                                                          jitter=jitter))
                frames.append(outcome.frames)
                phases = Counter(phase for phase, _ in recorder.frames)
                switches = sum(1 for _ in itertools.groupby(p for p, _ in recorder.frames)) - 1
                norms = [math.hypot(*errors) for errors in outcome.trace]
                below = [next((i for i, n in enumerate(norms) if n < limit), None)
                         for limit in (0.1, 0.05, 0.02)]
                by_dimension = Counter(recorder.frames)
                print(f"{label} target {target + 1} rep {rep}: {outcome.frames} frames, "
                      f"reached {outcome.reached}; "
                      + " ".join(f"{p} {phases[p]}" for p in PHASES)
                      + f"; switches {switches}; error < 0.1/0.05/0.02 at {below}")
                print("    per dimension: " + " ".join(
                    f"{d}:{p} {n}" for (p, d), n in sorted(by_dimension.items(),
                                                            key=lambda i: (str(i[0][1]),
                                                                           i[0][0]))))
        print(f"{label}: mean {sum(frames) / len(frames):.1f} frames over {len(frames)} runs")


if __name__ == "__main__":
    main()

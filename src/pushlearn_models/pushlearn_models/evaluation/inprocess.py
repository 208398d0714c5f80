"""The chapter-5 protocols run straight on the physics core, without a ROS graph.

``simulate_plan`` produces the same ``RecordedRun`` streams the experiment runner records to
a bag (reset, place the objects, constant action, one world state per control frame), so
the offline evaluation scores both alike; tests and model tuning use it. Move to target is
closed loop (§5.3.1): ``move_to_target`` lets the model act on the world every frame while
it keeps learning, as the model node does.
"""

from __future__ import annotations

import dataclasses
import math

from pushlearn_models.core.state import SHAPE_BOX, SHAPE_SPHERE, Action, ObjectState, Target
from pushlearn_models.core.state import WorldState as CoreWorldState

from . import protocol
from .metrics import TargetOutcome, score_target_run
from .offline import ModelSpec, RecordedRun, run_tasks

SCENARIO_ONE_BLOCK = "thesis"
SCENARIO_TWO_BLOCKS = "two_blocks"
SCENARIO_OBJECT_OBJECT = "object_object"


def scenario_for(spec: protocol.RunSpec) -> str:
    if spec.experiment == "object_object":
        return SCENARIO_OBJECT_OBJECT
    return SCENARIO_TWO_BLOCKS if protocol.RED_BLOCK in spec.objects else SCENARIO_ONE_BLOCK


def make_world(scenario: str, command_jitter_steps: int = 0, seed: int = 0):
    from pushlearn_sim.physics import World, load_scenario

    return World(load_scenario(scenario), command_jitter_steps=command_jitter_steps, seed=seed)


def world_state(world, decimals: int | None = None) -> CoreWorldState:
    """The physics core's snapshot as a core WorldState (what conversions.world_from_msg
    gives for the simulator's message; ``decimals`` rounds like its pose_decimals)."""
    snap = world.snapshot()
    positions, orientations = snap.positions, snap.orientations
    if decimals is not None:
        positions, orientations = positions.round(decimals), orientations.round(decimals)
    objects = []
    for i, spec in enumerate(snap.objects):
        x, y, z, w = orientations[i]
        norm = math.sqrt(x * x + y * y + z * z + w * w)
        yaw = math.atan2(2.0 * (w * z + x * y) / norm ** 2,
                         1.0 - 2.0 * (y * y + z * z) / norm ** 2)
        objects.append(ObjectState(
            name=spec.name, id=spec.id, shape=SHAPE_SPHERE if spec.shape == "sphere"
            else SHAPE_BOX, scale=spec.scale, x=float(positions[i][0]),
            y=float(positions[i][1]), yaw=yaw, vx=float(snap.linear_velocities[i][0]),
            vy=float(snap.linear_velocities[i][1]), wz=float(snap.angular_velocities[i][2]),
            is_static=spec.is_static))
    return CoreWorldState(frame=snap.frame, objects=tuple(objects), run=snap.run,
                          time=snap.time)


def place(world, spec: protocol.RunSpec) -> None:
    """Reset the world (new run) and put actuator and objects where the run starts."""
    world.reset()
    world.set_pose(protocol.ACTUATOR, spec.start[0], spec.start[1])
    for name, (x, y, yaw) in spec.objects.items():
        world.set_pose(name, x, y, quaternion=(0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)))


def simulate_run(world, spec: protocol.RunSpec, model=None,
                 decimals: int | None = None) -> RecordedRun:
    """One push run: ``spec.frames`` frames of the constant action, i.e. ``spec.frames + 1``
    world states — what the runner records when the model node answers ``spec.frames``
    world states with the command. With ``model`` the model learns every transition (the
    graph's online model)."""
    place(world, spec)
    action = Action(*spec.action)
    states = [world_state(world, decimals)]
    for _ in range(spec.frames):
        world.step(action.vx, action.vy)
        states.append(world_state(world, decimals))
        if model is not None:
            model.learn(states[-2], action, states[-1])
    return RecordedRun(spec=spec, worlds=tuple(states),
                       actions=(action,) * (len(states) - 1))


def simulate_plan(plan: list[protocol.RunSpec], command_jitter_steps: int = 0, seed: int = 0,
                  decimals: int | None = None) -> list[RecordedRun]:
    """Every push run of a plan on one fresh world of the matching scenario."""
    if not plan:
        return []
    world = make_world(scenario_for(plan[0]), command_jitter_steps, seed)
    try:
        return [simulate_run(world, spec, decimals=decimals) for spec in plan]
    finally:
        world.close()


def move_to_target(model_spec: ModelSpec, plan: list[protocol.RunSpec],
                   command_jitter_steps: int = 0, seed: int = 0) -> TargetOutcome:
    """§5.3.1: a fresh model learns the eight training runs, then acts every frame towards
    the target (learning on) until the combined error is below the tolerance or the frame
    limit is spent."""
    model = model_spec.create()
    world = make_world(SCENARIO_ONE_BLOCK, command_jitter_steps, seed)
    try:
        for spec in plan:
            if spec.role == protocol.TRAIN:
                model.reset_episode()
                simulate_run(world, spec, model=model)
        spec = plan[-1]
        target = Target(protocol.TARGET_OBJECT, *spec.target)
        place(world, spec)
        model.reset_episode()
        states = [world_state(world)]
        action = None
        for _ in range(spec.frames):
            position, orientation = target.errors(states[-1])
            if math.hypot(position, orientation) < protocol.TARGET_TOLERANCE:
                break
            action = model.act(states[-1], target)
            world.step(action.vx, action.vy)
            states.append(world_state(world))
            model.learn(states[-2], action, states[-1])
    finally:
        world.close()
    return score_target_run(target, states, spec.target_index, spec.fold,
                            protocol.TARGET_TOLERANCE, spec.frames)


def _target_task(args):
    model_spec, plan, jitter_steps = args
    return model_spec, move_to_target(model_spec, plan, jitter_steps, seed=plan[-1].fold)


def evaluate_move_to_target(models, repetitions: int = protocol.TARGET_REPETITIONS,
                            jitter: float = 0.0, workers: int = 2,
                            max_frames: int = protocol.TARGET_MAX_FRAMES,
                            command_jitter_steps: int = 0) -> list[tuple]:
    """(model spec, TargetOutcome) for every model x target x repetition. Without any
    jitter the repetitions of the deterministic world are identical: each target is run
    once per model and its outcome repeated for every repetition."""
    exact = jitter == 0 and command_jitter_steps == 0
    tasks = [(model, protocol.move_to_target_plan(t, rep, jitter=jitter,
                                                  max_frames=max_frames), command_jitter_steps)
             for model in models for t in range(len(protocol.TARGETS))
             for rep in range(1 if exact else repetitions)]
    results = run_tasks(_target_task, tasks, "move to target", workers)
    if exact:
        results = [(model, dataclasses.replace(outcome, repetition=rep))
                   for model, outcome in results for rep in range(repetitions)]
    return results


def _simulate_task(args):
    plan, jitter_steps, seed = args
    return simulate_plan(plan, jitter_steps, seed)


def simulate_plans(plans: list[list[protocol.RunSpec]], command_jitter_steps: int = 0,
                   workers: int = 2) -> list[RecordedRun]:
    """All runs of several plans (one fold each), simulated on ``workers`` processes."""
    tasks = [(plan, command_jitter_steps, plan[0].fold) for plan in plans if plan]
    runs = []
    for result in run_tasks(_simulate_task, tasks, "simulate", workers):
        runs.extend(result)
    return runs

"""The reliability tests' yardstick for "the model learned nothing that did not happen": the
standard open-loop prediction of the centre push, read from a model node over DDS.

From a reset world (actuator at its start, the block in front of it) the model node predicts
a test run (§5.2.1: open loop, nothing learned) of ``STANDARD_FRAMES`` frames of the push
(0, 0.5) m/s through the block's centre; the predicted last frame, bit for bit, is the
yardstick. A fault run and a control run on the same machine in the same test must give the
same one, each in a simulator started afresh once the model node is up (so that no frame
passes before the model answers): the models take their frame period from the difference
of two frames' simulated times, and simulated time runs on across resets, so the same push
learned at another simulated time differs in the last bits of its predictions.
"""

from conftest import installed_executable
from std_srvs.srv import Trigger

from pushlearn_msgs.srv import StartRun

CENTRE_PUSH = (0.0, 0.5)  # m/s
STANDARD_FRAMES = 100  # 1 s of pushing: the actuator moves 0.5 m
TRAINING_FRAMES = 150


def restart_simulator(client, sim, start_process):
    """Stop ``sim`` and start a fresh simulator (simulated time from 0 again); the new
    process, once this client has its first world state."""
    assert sim.stop() == 0, sim.output()
    assert "Traceback" not in sim.output(), sim.output()
    client.worlds.clear()
    fresh = start_process([installed_executable("pushlearn_sim", "sim_node")], name="sim")
    assert fresh.wait_for_output("scenario", 30), fresh.output()
    client.wait(lambda: client.worlds, what="the new simulator's first world state")
    return fresh


def reset_world(client) -> int:
    """Reset the simulator and wait until the model node has seen the new run's first frame;
    the new run id."""
    run = client.worlds[-1].run
    assert client.call("reset", Trigger.Request()).success
    client.wait(lambda: client.worlds[-1].run == run + 1, what="the reset world")
    client.wait(lambda: client.status and client.status[-1]["run"] == run + 1,
                what="the model node in the reset world")
    return run + 1


def simulated_time(world) -> int:
    """A WorldState message's stamp in ns."""
    return world.header.stamp.sec * 10**9 + world.header.stamp.nanosec


def train_centre_push(client, frames=TRAINING_FRAMES, velocity=CENTRE_PUSH) -> int:
    """A training run of ``frames`` frames from a reset world, driven by the model node; the
    simulated time (ns) of the run's first frame."""
    reset_world(client)
    start = simulated_time(client.worlds[-1])
    client.drive(frames, velocity=velocity)
    return start


def standard_prediction(client) -> list[tuple]:
    """(name, x, y, orientation z, orientation w) of every object in the model's open-loop
    prediction of the centre push's last frame."""
    run = reset_world(client)
    first = client.drive(STANDARD_FRAMES, mode=StartRun.Request.MODE_TEST)
    last = first + STANDARD_FRAMES

    def predicted():
        return [p for p in client.predictions if p.run == run and p.frame == last]

    client.wait(predicted, what=f"the prediction of frame {last} of run {run}")
    return [(m.name, m.pose.position.x, m.pose.position.y, m.pose.orientation.z,
             m.pose.orientation.w) for m in predicted()[-1].models]


def assert_no_traceback(*processes):
    for proc in processes:
        assert "Traceback" not in proc.output(), proc.output()

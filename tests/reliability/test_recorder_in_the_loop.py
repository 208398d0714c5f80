"""Recorder in the loop under CPU load: sim_node (lock-step, ``wait_for_recorder:=true``),
a gating model node and the recorder (``progress:=true``) as separate processes, with two
CPU-bound busy loops per core beside them; the bag must hold every world state, command and
prediction of the driven frames. Prints the achieved rate with ``-s``."""

import os
import signal
import subprocess
import sys
import time

from conftest import installed_executable
from pushlearn_bag.reader import bag_info, read_messages

pytest_plugins = ["node_fixtures"]

PUSHES = 8  # 150-frame pushes: 1,200 frames
FRAMES = 150
LOADS_PER_CORE = 2


def test_the_graph_under_cpu_load_records_every_frame(start_process, start_model, client,
                                                       tmp_path):
    sim = start_process([installed_executable("pushlearn_sim", "sim_node"), "--ros-args",
                         "-p", "wait_for_recorder:=true", "-p", "command_timeout:=0.0"],
                        name="sim")
    assert sim.wait_for_output("scenario", 30), sim.output()
    start_model("model:=gating")
    bag = tmp_path / "bag"
    recorder = start_process([installed_executable("pushlearn_bag", "recorder"),
                              "/world_state", "/actuator_command", "/prediction", "-o", str(bag),
                              "--ros-args", "-p", "progress:=true"], name="recorder")
    for topic in ("world_state", "actuator_command", "prediction"):
        assert recorder.wait_for_output(f"Subscribed to topic '/{topic}'", 60), \
            recorder.output()
    client.wait_model_ready()
    loops = [subprocess.Popen([sys.executable, "-c", "while True: pass"])
             for _ in range(LOADS_PER_CORE * (os.cpu_count() or 1))]
    try:
        started = time.monotonic()
        first = client.drive(FRAMES)
        for i in range(1, PUSHES):  # generous timeouts: the loaded graph runs slowly
            client.drive(FRAMES, velocity=(0.0, 0.5 if i % 2 == 0 else -0.5))
        elapsed = time.monotonic() - started
        load = os.getloadavg()[0]
    finally:
        for loop in loops:
            loop.kill()
            loop.wait()
    last = first + PUSHES * FRAMES
    recorder.proc.send_signal(signal.SIGINT)
    assert recorder.proc.wait(timeout=30) == 0, recorder.output()
    worlds, commands, predictions = set(), set(), set()
    for m in read_messages(bag):
        if m.topic == "/world_state":
            worlds.add(m.message.frame)
        elif m.topic == "/actuator_command":
            commands.add(m.message.frame)
        else:
            predictions.add(m.message.frame)
    print(f"\n{PUSHES * FRAMES} frames with {len(loops)} busy loops (load average "
          f"{load:.1f}) in {elapsed:.1f} s: {PUSHES * FRAMES / elapsed:.0f} frames/s")
    assert set(range(first, last + 1)) - worlds == set()
    assert set(range(first, last)) - commands == set()
    assert set(range(first + 1, last + 1)) - predictions == set()
    assert "0 frames missing (gaps in the frame counter)" in recorder.output()
    assert "0 samples reported lost" in recorder.output()
    assert bag_info(bag).custom_data["pushlearn.frames_missing"] == "0"
    # By the publisher's sequence numbers; the client's command publisher makes two on
    # /actuator_command, whose numbers cannot be told apart: not counted, not guessed.
    assert "/prediction: 0 messages missing" in recorder.output(), recorder.output()
    assert "/actuator_command: missing messages not counted (several publishers)" \
        in recorder.output(), recorder.output()

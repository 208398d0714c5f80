"""Signals on the scripts (issue 6, "Faults"): Ctrl-C (SIGINT to the foreground process
group) or SIGTERM stops every process a script started, without a traceback, closes the bag
(readable without reindex) and leaves no orphan process and no /dev/shm segment behind.

Processes are found by a unique marker in their environment (a script's children inherit
it); their shared-memory segments by /proc/<pid>/maps and fds while they run. LTTng-UST's
per-user wait files (/dev/shm/lttng-ust-wait-*) are created once per user by the tracing
library and are not per-process state, so they are not counted."""

import os
import signal
import subprocess
import time
import uuid
from pathlib import Path

import pytest
from conftest import REPO_ROOT, all_pids, installed_executable, processes_with, shm_files
from pushlearn_bag.reader import read_messages

SHM = "/dev/shm/"
SHARED_BY_DESIGN = ("lttng-ust-wait-",)


def script_shm_files(pids) -> set[str]:
    """/dev/shm names the processes map or hold open, without those shared by design."""
    return {n for n in shm_files(pids) if not n.startswith(SHARED_BY_DESIGN)}


class Script:
    def __init__(self, argv, log_path):
        self.marker = f"PUSHLEARN_SIGNAL_MARK={uuid.uuid4().hex}"
        env = dict(os.environ, **dict([self.marker.split("=", 1)]))
        self.log_path = log_path
        self.log = open(log_path, "wb")
        self.proc = subprocess.Popen(argv, stdout=self.log, stderr=subprocess.STDOUT, env=env,
                                     start_new_session=True)

    def output(self):
        return self.log_path.read_text(errors="replace")

    def wait_for(self, text, timeout):
        deadline = time.monotonic() + timeout
        while text not in self.output():
            assert self.proc.poll() is None and time.monotonic() < deadline, self.output()
            time.sleep(0.1)

    def interrupt(self, signum, timeout=60):
        """Send ``signum`` to the script's process group; (exit status, seconds to exit)."""
        sent = time.monotonic()
        os.killpg(self.proc.pid, signum)
        status = self.proc.wait(timeout)
        return status, time.monotonic() - sent

    def close(self):
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait()
        for pid in processes_with(self.marker):
            os.kill(pid, signal.SIGKILL)
        self.log.close()


@pytest.fixture
def script(tmp_path):
    started = []

    def _start(argv, name="script"):
        s = Script(argv, tmp_path / f"{name}.log")
        started.append(s)
        return s

    yield _start
    for s in started:
        s.close()


def assert_nothing_left(script, segments, existed_before):
    """No process of the script is left, and no /dev/shm segment it created: segments that
    existed before it started (shared port segments of other graphs, leftovers of killed
    processes) are not the script's."""
    time.sleep(0.5)
    assert processes_with(script.marker) == [], script.output()
    in_use = script_shm_files(all_pids())
    left = {n for n in segments - existed_before
            if (Path(SHM) / n).exists() and n not in in_use}
    assert not left, f"segments left behind: {sorted(left)}"
    assert "Traceback" not in script.output(), script.output()


SCRIPTS = {
    "sim.sh": ([], "scenario 'thesis'"),
    "model.sh": ([], "frame budget"),
    "record.sh": (["-a", "-o", "{bag}"], "Subscribed to topic '/world_state'"),
}


@pytest.mark.parametrize("name, signum", [
    ("sim.sh", signal.SIGINT), ("model.sh", signal.SIGTERM), ("record.sh", signal.SIGINT),
    ("record.sh", signal.SIGTERM),
    pytest.param("sim.sh", signal.SIGTERM, marks=pytest.mark.soak),
    pytest.param("model.sh", signal.SIGINT, marks=pytest.mark.soak),
], ids=["sim.sh-INT", "model.sh-TERM", "record.sh-INT", "record.sh-TERM", "sim.sh-TERM",
        "model.sh-INT"])
def test_signal_stops_a_node_script_cleanly(ros_domain, start_process, script, tmp_path, name,
                                            signum):
    bag = tmp_path / "bag"
    existed_before = set(os.listdir(SHM))
    if name == "record.sh":  # something to record: a free-running simulator
        start_process([installed_executable("pushlearn_sim", "sim_node"), "--ros-args",
                       "-p", "mode:=realtime"], name="sim")
    args, ready = SCRIPTS[name]
    s = script([str(REPO_ROOT / "scripts" / name), *(a.format(bag=bag) for a in args)], name)
    s.wait_for(ready, 60)
    time.sleep(1.0)
    pids = processes_with(s.marker)
    assert pids, "the script's processes carry the marker"
    segments = script_shm_files(pids)
    assert any(n.startswith("fastrtps_") for n in segments), segments
    status, seconds = s.interrupt(signum)
    assert status in (0, 130, 143, -signum), (status, s.output())
    assert seconds < 15
    assert_nothing_left(s, segments, existed_before)
    print(f"{name} stopped {seconds:.1f} s after {signal.Signals(signum).name}, exit {status}, "
          f"{len(pids)} processes and {len(segments)} /dev/shm segments gone")
    if name == "record.sh":
        assert (bag / "metadata.yaml").is_file()
        topics = {m.topic for m in read_messages(bag)}  # no UnfinishedBagError: closed
        assert "/world_state" in topics, topics


@pytest.mark.soak  # ~30 s; Ctrl-C on demo.sh runs by default in tests/nodes/test_scripts.py
def test_sigterm_on_demo_stops_the_graph_and_closes_the_bag(script, tmp_path):
    existed_before = set(os.listdir(SHM))
    s = script([str(REPO_ROOT / "scripts" / "demo.sh"), "--out", str(tmp_path)], "demo")
    s.wait_for("running 5 training", 240)
    time.sleep(3.0)
    pids = processes_with(s.marker)
    assert len(pids) >= 5  # the script, sim, model, recorder, runner
    segments = script_shm_files(pids)
    status, seconds = s.interrupt(signal.SIGTERM)
    assert status == 143, s.output()
    assert_nothing_left(s, segments, existed_before)
    assert "terminated: stopping the graph" in s.output()
    assert (tmp_path / "bag" / "metadata.yaml").is_file()
    assert any(m.topic == "/world_state" for m in read_messages(tmp_path / "bag"))
    print(f"demo.sh stopped {seconds:.1f} s after SIGTERM")

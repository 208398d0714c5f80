"""scripts/demo.sh and scripts/reproduce.sh stop every process they started when interrupted
(Ctrl-C), closing the bag; nothing is left behind."""

import contextlib
import os
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

from conftest import REPO_ROOT, processes_with

# Runs argv[1:] with SIGINT at its default, as in a terminal: a test process started in the
# background of a non-interactive shell ignores SIGINT, its children inherit that, and bash
# can neither trap nor reset a signal ignored on entry.
WITH_DEFAULT_SIGINT = ("import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_DFL); "
                       "os.execv(sys.argv[1], sys.argv[1:])")


def command_lines(marker: str) -> list[str]:
    lines = []
    for pid in processes_with(marker):
        try:
            lines.append(Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode())
        except OSError:
            continue
    return lines


@contextlib.contextmanager
def marked_script(args: list[str], log_path: Path):
    """Run a script in its own session with a unique marker in its environment (so that
    every process it starts can be found) and yield (process, marker); whatever it or its
    nodes leave running is killed afterwards, so a failed test leaves nothing behind."""
    marker = f"PUSHLEARN_TEST_MARK={uuid.uuid4().hex}"
    env = dict(os.environ, **dict([marker.split("=", 1)]))
    log = open(log_path, "wb")
    proc = subprocess.Popen([sys.executable, "-c", WITH_DEFAULT_SIGINT, *args], stdout=log,
                            stderr=subprocess.STDOUT, env=env, start_new_session=True)
    try:
        yield proc, marker
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGINT)
            try:
                proc.wait(30)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
        for pid in processes_with(marker):
            os.kill(pid, signal.SIGKILL)
        log.close()


def ctrl_c(proc, marker: str) -> list[str]:
    """Send what Ctrl-C sends to the foreground group; the script must end with status 130.
    Returns the command lines of the marked processes still running half a second later."""
    os.killpg(proc.pid, signal.SIGINT)
    assert proc.wait(60) == 130
    time.sleep(0.5)
    return command_lines(marker)


def test_ctrl_c_on_demo_leaves_no_orphans_and_a_closed_bag(tmp_path):
    log_path = tmp_path / "demo.log"
    with marked_script([str(REPO_ROOT / "scripts" / "demo.sh"), "--out", str(tmp_path)],
                       log_path) as (demo, marker):
        deadline = time.monotonic() + 180
        while b"running 5 training" not in log_path.read_bytes():
            assert demo.poll() is None and time.monotonic() < deadline, log_path.read_text()
            time.sleep(0.2)
        started = ("sim_node", "model_node", "recorder", "push_task_runner")
        deadline = time.monotonic() + 30
        while not all(any(name in line for line in command_lines(marker)) for name in started):
            assert time.monotonic() < deadline, command_lines(marker)
            time.sleep(0.2)
        leftovers = ctrl_c(demo, marker)
    assert leftovers == []
    assert (tmp_path / "bag" / "metadata.yaml").is_file()
    assert "interrupted: stopping the graph" in log_path.read_text()


def test_sigkill_on_demo_its_nodes_stop_by_themselves_and_close_the_bag(tmp_path):
    """SIGKILL runs no trap: the nodes see the script gone (PUSHLEARN_STOP_WITH_PID, polled
    every 0.25 s) and stop as on SIGTERM; the recorder closes its bag."""
    log_path = tmp_path / "demo.log"
    with marked_script([str(REPO_ROOT / "scripts" / "demo.sh"), "--out", str(tmp_path)],
                       log_path) as (demo, marker):
        started = ("sim_node", "model_node", "recorder", "push_task_runner")
        deadline = time.monotonic() + 180
        while not all(any(name in line for line in command_lines(marker)) for name in started):
            assert demo.poll() is None and time.monotonic() < deadline, log_path.read_text()
            time.sleep(0.2)
        os.killpg(demo.pid, signal.SIGKILL)
        demo.wait(30)
        # 30 s: the recorder's flush and close of its bag on the loaded 2-core host
        deadline = time.monotonic() + 30
        while command_lines(marker) and time.monotonic() < deadline:
            time.sleep(0.2)
        leftovers = command_lines(marker)
    assert leftovers == []
    assert (tmp_path / "bag" / "metadata.yaml").is_file()
    logs = "".join(path.read_text(errors="replace") for path in (tmp_path / "logs").glob("*"))
    assert logs.count("has ended: stopping") >= len(started), logs


def test_reproduce_rejects_bad_arguments():
    script = str(REPO_ROOT / "scripts" / "reproduce.sh")
    for args, message in ((["--folds", "0"], "--folds must be >= 1"),
                          (["--chunk", "two"], "--chunk must be >= 1"),
                          (["--hosts", "1"], "--hosts must be 2..26"),
                          (["--only", "online,dance"], "--only takes two_objects"),
                          (["--dance"], "unknown argument '--dance'")):
        done = subprocess.run([script, *args], capture_output=True, text=True, timeout=30)
        assert done.returncode == 2 and message in done.stderr


def test_ctrl_c_on_reproduce_stops_both_graphs_and_the_evaluation(tmp_path):
    log_path = tmp_path / "reproduce.log"
    args = [str(REPO_ROOT / "scripts" / "reproduce.sh"), "--out", str(tmp_path),
            "--folds", "2", "--repetitions", "1"]
    with marked_script(args, log_path) as (run, marker):
        # both graphs with their four nodes each, and the evaluation following the bags
        wanted = {"sim_node": 2, "model_node": 2, "recorder": 2, "push_task_runner": 2,
                  "--follow": 1}
        deadline = time.monotonic() + 180
        while not all(sum(name in line for line in command_lines(marker)) >= count
                      for name, count in wanted.items()):
            assert run.poll() is None and time.monotonic() < deadline, log_path.read_text()
            time.sleep(0.2)
        leftovers = ctrl_c(run, marker)
    assert leftovers == []
    text = log_path.read_text()
    assert "interrupted: stopping both graphs and the evaluation" in text
    assert "Traceback" not in text

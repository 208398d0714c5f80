"""scripts/demo.sh and scripts/reproduce.sh stop every process they started when interrupted
(Ctrl-C), closing the bag; nothing is left behind."""

import os
import signal
import subprocess
import time
import uuid
from pathlib import Path

from conftest import REPO_ROOT, processes_with


def command_lines(marker: str) -> list[str]:
    lines = []
    for pid in processes_with(marker):
        try:
            lines.append(Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode())
        except OSError:
            continue
    return lines


def test_ctrl_c_on_demo_leaves_no_orphans_and_a_closed_bag(tmp_path):
    marker = f"PUSHLEARN_TEST_MARK={uuid.uuid4().hex}"
    env = dict(os.environ, **dict([marker.split("=", 1)]))
    log = open(tmp_path / "demo.log", "wb")
    demo = subprocess.Popen([str(REPO_ROOT / "scripts" / "demo.sh"), "--out", str(tmp_path)],
                            stdout=log, stderr=subprocess.STDOUT, env=env,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 180
        while b"running 5 training" not in (tmp_path / "demo.log").read_bytes():
            assert demo.poll() is None and time.monotonic() < deadline, \
                (tmp_path / "demo.log").read_text()
            time.sleep(0.2)
        started = ("sim_node", "model_node", "recorder", "push_task_runner")
        deadline = time.monotonic() + 30
        while not all(any(name in line for line in command_lines(marker)) for name in started):
            assert time.monotonic() < deadline, command_lines(marker)
            time.sleep(0.2)
        os.killpg(demo.pid, signal.SIGINT)  # what Ctrl-C sends to the foreground group
        assert demo.wait(60) == 130
        time.sleep(0.5)
        leftovers = processes_with(marker)
    finally:
        if demo.poll() is None:
            os.killpg(demo.pid, signal.SIGINT)
            try:
                demo.wait(30)
            except subprocess.TimeoutExpired:
                os.killpg(demo.pid, signal.SIGKILL)
        for pid in processes_with(marker):  # a failed test must not leave its nodes behind
            os.kill(pid, signal.SIGKILL)
        log.close()
    assert leftovers == []
    assert (tmp_path / "bag" / "metadata.yaml").is_file()
    assert "interrupted: stopping the graph" in (tmp_path / "demo.log").read_text()


def test_reproduce_rejects_bad_arguments():
    script = str(REPO_ROOT / "scripts" / "reproduce.sh")
    for args, message in ((["--folds", "0"], "--folds must be >= 1"),
                          (["--chunk", "two"], "--chunk must be >= 1"),
                          (["--dance"], "unknown argument '--dance'")):
        done = subprocess.run([script, *args], capture_output=True, text=True, timeout=30)
        assert done.returncode == 2 and message in done.stderr


def test_ctrl_c_on_reproduce_stops_both_graphs_and_the_evaluation(tmp_path):
    marker = f"PUSHLEARN_TEST_MARK={uuid.uuid4().hex}"
    env = dict(os.environ, **dict([marker.split("=", 1)]))
    log_path = tmp_path / "reproduce.log"
    log = open(log_path, "wb")
    script = str(REPO_ROOT / "scripts" / "reproduce.sh")
    run = subprocess.Popen([script, "--out", str(tmp_path), "--folds", "2", "--repetitions", "1"],
                           stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True)
    try:
        # both graphs with their four nodes each, and the evaluation following the bags
        wanted = {"sim_node": 2, "model_node": 2, "recorder": 2, "push_task_runner": 2,
                  "--follow": 1}
        deadline = time.monotonic() + 180
        while not all(sum(name in line for line in command_lines(marker)) >= count
                      for name, count in wanted.items()):
            assert run.poll() is None and time.monotonic() < deadline, log_path.read_text()
            time.sleep(0.2)
        os.killpg(run.pid, signal.SIGINT)  # what Ctrl-C sends to the foreground group
        assert run.wait(60) == 130
        time.sleep(0.5)
        leftovers = command_lines(marker)
    finally:
        if run.poll() is None:
            os.killpg(run.pid, signal.SIGINT)
            try:
                run.wait(30)
            except subprocess.TimeoutExpired:
                os.killpg(run.pid, signal.SIGKILL)
        for pid in processes_with(marker):  # a failed test must not leave its nodes behind
            os.kill(pid, signal.SIGKILL)
        log.close()
    assert leftovers == []
    text = log_path.read_text()
    assert "interrupted: stopping both graphs and the evaluation" in text
    assert "Traceback" not in text

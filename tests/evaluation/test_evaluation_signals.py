"""The evaluate command stops cleanly on SIGTERM, with its worker processes."""

import os
import signal
import subprocess
import time
from pathlib import Path

from conftest import installed_executable


def _children(pid):
    found = []
    for proc in Path("/proc").iterdir():
        if proc.name.isdigit():
            try:
                fields = (proc / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                found.append(int(proc.name))
    return found


def test_sigterm_stops_evaluate_and_its_workers(tmp_path):
    log = tmp_path / "evaluate.log"
    with open(log, "wb") as out:
        proc = subprocess.Popen(
            [installed_executable("pushlearn_models", "evaluate"), "--out", str(tmp_path / "o"),
             "--simulate", "learning_curve", "--folds", "6", "--models", "nearest_neighbour",
             "--workers", "2"], stdout=out, stderr=subprocess.STDOUT, start_new_session=True)
        try:
            deadline = time.monotonic() + 60
            while not _children(proc.pid) and time.monotonic() < deadline:
                time.sleep(0.1)
            workers = _children(proc.pid)
            assert workers, "evaluate started no worker processes"
            time.sleep(1.0)
            proc.send_signal(signal.SIGTERM)
            assert proc.wait(timeout=30) == 130
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
    text = log.read_text()
    assert "interrupted, nothing written" in text and "Traceback" not in text
    assert not (tmp_path / "o" / "results.json").exists()
    time.sleep(0.5)
    assert not [pid for pid in workers if "spawn_main" in _cmdline(pid)]


def _cmdline(pid):
    try:
        return Path(f"/proc/{pid}/cmdline").read_text(errors="replace")
    except OSError:  # gone
        return ""

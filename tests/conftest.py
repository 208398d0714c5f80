"""Shared fixtures: an exclusive ROS_DOMAIN_ID per test and Fast DDS shared-memory cleanup.

Several pytest processes may run on this machine at once, so domain ids are handed out
through exclusive file locks, not by counting within one process.
"""

import fcntl
import os
import subprocess
import time
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]
DOMAIN_RANGE = range(20, 120)
LOCK_DIR = Path("/tmp/pushlearn-test-domains")


def _released_at(domain) -> float:
    try:
        return (LOCK_DIR / f"{domain}.lock").stat().st_mtime
    except FileNotFoundError:
        return 0.0


def _acquire_domain():
    """The free domain id released longest ago, locked. A domain just released may still
    hold the nodes of the test before it (a process that takes a while to stop under load):
    taking the least recently used one keeps the next test out of their way."""
    LOCK_DIR.mkdir(exist_ok=True)
    for domain in sorted(DOMAIN_RANGE, key=_released_at):
        handle = open(LOCK_DIR / f"{domain}.lock", "a")  # "a": opening leaves its mtime
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.close()
            continue
        return domain, handle
    raise RuntimeError(f"no free ROS_DOMAIN_ID in {DOMAIN_RANGE}")


def _release_domain(handle):
    """Stamp the release time (the lock file's mtime) and unlock."""
    os.utime(handle.name)
    handle.close()


@pytest.fixture
def ros_domain(monkeypatch):
    """An exclusive ROS_DOMAIN_ID for this test, set in os.environ (so child processes
    started with the default environment inherit it) and returned as an int."""
    domain, handle = _acquire_domain()
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    try:
        yield domain
    finally:
        _release_domain(handle)


class NodeProcess:
    """A node (or any command) started in its own process group; stopped with SIGINT,
    then SIGKILL, when the test ends. Output goes to a log file the test can read."""

    def __init__(self, args, log_path, env=None):
        self.args = list(args)
        self.log_path = Path(log_path)
        self._log = open(self.log_path, "wb")
        self.proc = subprocess.Popen(
            self.args, stdout=self._log, stderr=subprocess.STDOUT,
            env=env, start_new_session=True)

    def output(self):
        return self.log_path.read_text(errors="replace")

    def wait_for_output(self, text, timeout=20.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if text in self.output():
                return True
            if self.proc.poll() is not None:
                return text in self.output()
            time.sleep(0.05)
        return False

    def stop(self, timeout=10.0):
        if self.proc.poll() is None:
            try:
                os.killpg(self.proc.pid, 2)
                self.proc.wait(timeout=timeout)
            except (subprocess.TimeoutExpired, ProcessLookupError):
                try:
                    os.killpg(self.proc.pid, 9)
                except ProcessLookupError:
                    pass
                self.proc.wait()
        self._log.close()
        return self.proc.returncode


@pytest.fixture
def start_process(ros_domain, tmp_path):
    """Factory: start_process([...]) -> NodeProcess, stopped automatically at teardown."""
    started = []

    def _start(args, name=None, env=None):
        name = name or Path(str(args[0])).name
        proc = NodeProcess(args, tmp_path / f"{name}-{len(started)}.log", env=env)
        started.append(proc)
        return proc

    yield _start
    for proc in reversed(started):
        proc.stop()


def installed_executable(package, executable):
    """Path of <prefix>/lib/<package>/<executable> on AMENT_PREFIX_PATH, as `ros2 run` finds it."""
    for prefix in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        candidate = Path(prefix) / "lib" / package / executable
        if prefix and candidate.is_file() and os.access(candidate, os.X_OK):
            return str(candidate)
    raise FileNotFoundError(f"{package}/{executable} not found on AMENT_PREFIX_PATH "
                            "(run scripts/setup.sh and source scripts/env.sh)")


def all_pids() -> list[int]:
    return [int(p.name) for p in Path("/proc").iterdir() if p.name.isdigit()]


def processes_with(marker: str) -> list[int]:
    """Pids of the live processes whose environment holds ``marker``."""
    pids = []
    for pid in all_pids():
        try:
            if marker.encode() in Path(f"/proc/{pid}/environ").read_bytes():
                pids.append(pid)
        except OSError:
            continue
    return pids


def shm_files(pids) -> set[str]:
    """/dev/shm names the processes map or hold open."""
    names = set()
    for pid in pids:
        proc = Path("/proc") / str(pid)
        try:
            for line in (proc / "maps").read_text().splitlines():
                if "/dev/shm/" in line:
                    names.add(line.split("/dev/shm/", 1)[1].strip().removesuffix(" (deleted)"))
            for fd in (proc / "fd").iterdir():
                target = os.readlink(fd)
                if target.startswith("/dev/shm/"):
                    names.add(target[len("/dev/shm/"):])
        except OSError:
            continue
    return names


def pytest_sessionfinish(session, exitstatus):
    """Remove Fast DDS shared-memory segments that no live process holds any more
    (those our test processes left behind when they were killed)."""
    in_use = shm_files(all_pids())
    leftovers = [*Path("/dev/shm").glob("fastrtps_*"), *Path("/dev/shm").glob("sem.fastrtps_*")]
    for path in leftovers:
        if path.name not in in_use:
            try:
                path.unlink()
            except OSError:
                pass

"""The graph across network hosts with link faults: scripts/multihost.sh --faults (sim, model,
recorder and runner on four network namespaces; the model's and the recorder's cable pulled
for 2 s, the simulator's egress limited by tc tbf) against scripts/demo.sh on this machine.

Both runs are lock-step, same seed, same machine: their results agreed bit for bit in 2 of 3
measured runs; in the third the simulator had stepped run 0 (before the runner's first reset)
twice while discovery across the hosts was still going on, which left the errors up to
1e-14 apart (multihost.sh now keeps run 0 still). The per-run errors are compared within
1e-9 m / 1e-9 rad: five orders of magnitude above that float noise and six below the
errors themselves (1e-3 to 1e-1 m). What the faults could corrupt is also counted directly:
frames learned, not applied, missing. The multi-host run starts right after a first
one killed with SIGKILL mid-experiment, which leaves its namespaces and nodes behind: the
second run must remove them and work. Needs root and network namespaces (skipped otherwise);
~1.5 min on the loaded 2-core host. Ctrl-C (SIGINT) and SIGTERM mid-experiment stop the graph
and remove the hosts (~4 s each).
"""

import json
import math
import os
import signal
import subprocess
import time
import uuid

import pytest
from conftest import REPO_ROOT, processes_with

SCRIPT_TIMEOUT = 600  # s; a run takes 30-60 s on the loaded host


def _namespaces():
    listing = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout
    return [line.split()[0] for line in listing.splitlines() if line.startswith("pl-")]


def _links_in_root():
    listing = subprocess.run(["ip", "-o", "link", "show"], capture_output=True, text=True).stdout
    return [line.split(": ")[1].split("@")[0] for line in listing.splitlines()
            if line.split(": ")[1].startswith(("pl-", "veth"))]


def _can_make_namespaces():
    if os.geteuid() != 0:
        return "network namespaces need root"
    probe = f"pl-probe-{os.getpid()}"
    made = subprocess.run(["ip", "netns", "add", probe], capture_output=True, text=True)
    if made.returncode != 0:
        return f"cannot create a network namespace: {made.stderr.strip()}"
    subprocess.run(["ip", "netns", "del", probe], check=True)
    return None


def _run(args, env, log):
    with open(log, "wb") as out:
        return subprocess.run(args, env=env, stdout=out, stderr=subprocess.STDOUT,
                              timeout=SCRIPT_TIMEOUT).returncode


TOLERANCE = 1e-9  # m and rad; see the module docstring


def _numbers(value, path=""):
    """Flatten nested dicts/lists into {path: number} (the recorded bag's name left out)."""
    if isinstance(value, dict):
        return {key: number for name, item in value.items()
                for key, number in _numbers(item, f"{path}/{name}").items()}
    if isinstance(value, list):
        return {key: number for i, item in enumerate(value)
                for key, number in _numbers(item, f"{path}/{i}").items()}
    if isinstance(value, bool | str) or value is None:
        return {path: value}
    return {path: float(value)}


def _assert_close(actual, expected):
    actual, expected = _numbers(actual), _numbers(expected)
    assert actual.keys() == expected.keys()
    far = {key: (actual[key], expected[key]) for key in expected
           if actual[key] != expected[key] and not (
               isinstance(expected[key], float) and
               math.isclose(actual[key], expected[key], rel_tol=0, abs_tol=TOLERANCE))}
    assert far == {}, far


def _metrics(report_dir):
    results = json.loads((report_dir / "results.json").read_text())["results"]
    return [{key: row[key] for key in ("experiment", "kind", "preset", "n", "metrics")}
            for row in results]


def _signal_mid_experiment(env, out, log, signum):
    """Start multihost.sh, send it ``signum`` once its runner runs; returns its exit status."""
    with open(log, "wb") as handle:
        script = subprocess.Popen([str(REPO_ROOT / "scripts" / "multihost.sh"), "--out",
                                   str(out)], env=env, stdout=handle, stderr=subprocess.STDOUT)
    deadline = time.monotonic() + 180
    while b"running 5 training" not in log.read_bytes():
        assert script.poll() is None and time.monotonic() < deadline, log.read_text()
        time.sleep(0.1)
    script.send_signal(signum)
    return script.wait(timeout=120)


def _marked_env():
    marker = uuid.uuid4().hex
    return dict(os.environ, PUSHLEARN_MULTIHOST_TEST=marker), f"PUSHLEARN_MULTIHOST_TEST={marker}"


def _skip_without_namespaces():
    reason = _can_make_namespaces()
    if reason:
        pytest.skip(reason)


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["INT", "TERM"])
def test_a_signal_mid_experiment_stops_the_graph_and_removes_the_hosts(tmp_path, signum):
    _skip_without_namespaces()
    env, marker = _marked_env()
    status = _signal_mid_experiment(env, tmp_path / "out", tmp_path / "log", signum)
    log = (tmp_path / "log").read_text()
    assert status == 128 + signum, log
    assert "stopping the graph" in log and "Traceback" not in log, log
    assert _namespaces() == []
    assert _links_in_root() == []
    assert processes_with(marker) == []
    assert (tmp_path / "out" / "bag" / "metadata.yaml").is_file(), "the bag must be closed"


# soak: in a full-suite run on the loaded 2-core machine it passed only at its third try once
# (scripts/test.sh reruns); run by scripts/soak.sh until the cause is known
@pytest.mark.soak
def test_multihost_with_faults_gives_the_demo_results_and_leaves_nothing(tmp_path):
    _skip_without_namespaces()
    env, marker = _marked_env()
    assert _run([str(REPO_ROOT / "scripts" / "demo.sh"), "--out", str(tmp_path / "demo")],
                env, tmp_path / "demo.log") == 0, (tmp_path / "demo.log").read_text()

    assert _signal_mid_experiment(env, tmp_path / "killed", tmp_path / "killed.log",
                                  signal.SIGKILL) == -signal.SIGKILL
    assert "pl-model" in _namespaces(), "the killed run must leave its hosts for the check"
    assert processes_with(marker), "the killed run must leave its nodes for the check"

    out = tmp_path / "multihost"
    status = _run([str(REPO_ROOT / "scripts" / "multihost.sh"), "--out", str(out), "--faults"],
                  env, tmp_path / "multihost.log")
    log = (tmp_path / "multihost.log").read_text()
    assert status == 0, log
    assert "removing the test hosts of an earlier run" in log
    # Nothing is left: no namespace, no link in the root namespace, no process of either run.
    assert _namespaces() == []
    assert _links_in_root() == []
    assert processes_with(marker) == []

    audit = json.loads((out / "multihost.json").read_text())
    demo_runs = json.loads((tmp_path / "demo" / "results.json").read_text())["points"]
    _assert_close(json.loads((out / "results.json").read_text())["points"], demo_runs)
    _assert_close(_metrics(out / "report"), _metrics(tmp_path / "demo" / "report"))
    # 0 frames learned that did not happen: every frame the simulator stepped was answered,
    # none timed out while the model was cut off, and the model learned 5 x 150 frames.
    worlds = audit["world_states"]
    assert worlds["applied_status"].keys() == {"ANSWERED", "NONE"}, worlds
    assert worlds["applied_status_run_0"].keys() == {"NONE"}, worlds  # run 0 never stepped
    assert audit["model_status"]["not_applied"] == 0
    assert audit["model_status"]["learned"] == 5 * 150
    # The bag is complete: every frame of every run, as the recorder itself counted.
    assert worlds["frames_missing"] == 0 and worlds["recorder_frames_missing"] == 0
    assert worlds["recorder_samples_lost"] == 0
    assert worlds["applied_status"]["ANSWERED"] == 26 * 150
    # Lock-step paused for each cable cut (no frame rate of a running graph meanwhile) and
    # resumed after it; the bandwidth limit slowed the graph down.
    for fault in ("model_cable", "recorder_cable"):
        figures = audit["faults"][fault]
        assert figures["longest_pause_s"] > 1.0, (fault, figures)
        assert figures["resumed_after_end_s"] is not None, (fault, figures)
    assert audit["faults"]["sim_bandwidth"]["frames_per_s_during"] < \
        audit["lockstep"]["frames_per_s"], audit
    # No packet of the graph in the root namespace; the switch capture saw the graph.
    assert audit["rtps"]["root_packets"] == 0, audit["rtps"]
    assert audit["rtps"]["switch_packets"] > 1000, audit["rtps"]
    assert audit["rtps"]["graph_participants"] == 4, audit["rtps"]
    assert audit["rtps"]["controls_seen"]["root"] > 0, "the root capture must see its control"

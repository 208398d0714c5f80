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
one killed with SIGKILL mid-experiment, which leaves its namespaces behind (its nodes stop
by themselves once the script is gone, PUSHLEARN_STOP_WITH_PID, the recorder closing its
bag): the second run must remove them and work. Each run names its hosts pl<PID>-* (PID: its
script's), so that a multihost.sh of another checkout's tests on the same machine neither
refuses this one nor tears down its hosts, and the checks of what is left look at this test's
runs only. Needs root and network namespaces (skipped otherwise); 2.5-5 min on the loaded
2-core host. Ctrl-C (SIGINT) and SIGTERM mid-experiment stop the graph and remove the hosts
(~4 s each).
"""

import json
import re
import signal
import subprocess
import time

import pytest
from conftest import REPO_ROOT, processes_with
from namespace_hosts import (
    bag_audit,
    evaluation_rows,
    far_apart,
    links_in_root,
    marked_env,
    missing_from,
    namespaces,
    run_script,
    skip_without_namespaces,
)

SCRIPT_TIMEOUT = 600  # s; a run takes 30-60 s on the loaded host
TOLERANCE = 1e-9  # m and rad; see the module docstring


def _assert_close(actual, expected):
    far = far_apart(actual, expected, TOLERANCE)
    assert far == {}, far


def _hosts_of(log: str) -> str:
    """The prefix of the hosts a multihost.sh run made (``pl<PID>-``), from its log."""
    return re.search(r"\] hosts (pl[0-9]+-)", log).group(1)


def _signal_mid_experiment(env, out, log, signum):
    """Start multihost.sh, send it ``signum`` once its runner runs; returns its exit status
    and its hosts' prefix."""
    with open(log, "wb") as handle:
        script = subprocess.Popen([str(REPO_ROOT / "scripts" / "multihost.sh"), "--out",
                                   str(out)], env=env, stdout=handle, stderr=subprocess.STDOUT)
    deadline = time.monotonic() + 180
    while b"running 5 training" not in log.read_bytes():
        assert script.poll() is None and time.monotonic() < deadline, log.read_text()
        time.sleep(0.1)
    script.send_signal(signum)
    return script.wait(timeout=120), _hosts_of(log.read_text())


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["INT", "TERM"])
def test_a_signal_mid_experiment_stops_the_graph_and_removes_the_hosts(tmp_path, signum):
    skip_without_namespaces()
    env, marker = marked_env()
    status, hosts = _signal_mid_experiment(env, tmp_path / "out", tmp_path / "log", signum)
    log = (tmp_path / "log").read_text()
    assert status == 128 + signum, log
    assert "stopping the graph" in log and "Traceback" not in log, log
    assert namespaces(hosts) == []
    assert links_in_root() == []
    assert processes_with(marker) == []
    assert (tmp_path / "out" / "bag" / "metadata.yaml").is_file(), "the bag must be closed"


@pytest.mark.timeout(900)  # three scripts: 2.5 min on the loaded host, 4-5 min seen beside others
def test_multihost_with_faults_gives_the_demo_results_and_leaves_nothing(tmp_path):
    skip_without_namespaces()
    env, marker = marked_env()
    demo = [str(REPO_ROOT / "scripts" / "demo.sh"), "--out", str(tmp_path / "demo")]
    assert run_script(demo, env, tmp_path / "demo.log", SCRIPT_TIMEOUT) == 0, \
        (tmp_path / "demo.log").read_text()

    status, killed = _signal_mid_experiment(env, tmp_path / "killed", tmp_path / "killed.log",
                                            signal.SIGKILL)
    assert status == -signal.SIGKILL
    assert f"{killed}model" in namespaces(killed), "the killed run must leave its hosts"
    deadline = time.monotonic() + 30  # the recorder's close of its bag on the loaded host
    while processes_with(marker) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert processes_with(marker) == [], "the killed run's nodes must stop by themselves"
    assert (tmp_path / "killed" / "bag" / "metadata.yaml").is_file(), "its bag must be closed"

    out = tmp_path / "multihost"
    multihost = [str(REPO_ROOT / "scripts" / "multihost.sh"), "--out", str(out), "--faults"]
    status = run_script(multihost, env, tmp_path / "multihost.log", SCRIPT_TIMEOUT)
    log = (tmp_path / "multihost.log").read_text()
    assert status == 0, log
    assert f"removing the test hosts of an earlier run: {killed}" in log, log
    # Nothing is left: no namespace, no link in the root namespace, no process of either run.
    assert namespaces(killed) == [] and namespaces(_hosts_of(log)) == []
    assert links_in_root() == []
    assert processes_with(marker) == []

    audit = json.loads((out / "multihost.json").read_text())
    demo_runs = json.loads((tmp_path / "demo" / "results.json").read_text())["points"]
    _assert_close(json.loads((out / "results.json").read_text())["points"], demo_runs)
    # Every answered frame's prediction is in the bag or counted missing: under load one of
    # 3,900 predictions once did not reach the recorder though published (model_status
    # 'predicted' 3,900), and that bag's evaluation differed (RELIABILITY.md). The offline
    # evaluations are compared where neither bag misses a prediction.
    predictions = audit["predictions"]
    demo_audit = bag_audit(tmp_path / "demo" / "bag")
    demo_predictions = demo_audit["predictions"]
    for counted in (predictions, demo_predictions):
        assert counted["count"] + counted["missing"] == 26 * 150, counted
        assert counted["other"] == 0 and counted["repeated"] == 0, counted
    print(f"predictions missing: {predictions['missing']} across hosts, "
          f"{demo_predictions['missing']} on loopback")
    # The recorder counted them itself (gaps in the model's sequence numbers): one
    # prediction per answered frame, so the two counts agree.
    assert predictions["recorder_missing"] == str(predictions["missing"]), predictions
    print(f"commands counted missing: {audit['commands']['recorder_missing']} across hosts, "
          f"{demo_audit['commands']['recorder_missing']} on loopback")
    # A command missing from a bag changes its evaluation too (the actions are read from
    # the recorded commands), so the evaluations are compared only with both bags complete.
    if missing_from(audit) == missing_from(demo_audit) == 0:
        _assert_close(evaluation_rows(out / "report"),
                      evaluation_rows(tmp_path / "demo" / "report"))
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

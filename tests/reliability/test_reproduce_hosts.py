"""scripts/reproduce.sh --hosts 2: the chapter-5 jobs on two simulator+model host pairs
(network namespaces pl<PID>-sim1/model1 and -sim2/model2, each pair its own ROS_DOMAIN_ID)
give the single-host run's results, and the run after one killed with SIGKILL works.

The job set is kept small: fixed training (graph_a, gating model, on pair 1) and the online
variant (graph_b, interaction model, on pair 2), ~80 s a run with their evaluation. Both runs
are lock-step, same seeds, same machine: their results.json values were bit-identical in the
runs compared (PERFORMANCE.md); they are compared within 1e-9 m / rad, as in
test_multihost.py, far below the errors themselves (1e-3 to 1e-1 m). The killed run
(SIGKILL to its whole process group, so that only its setsid nodes survive, on its hosts)
leaves its namespaces; its nodes stop by themselves (PUSHLEARN_STOP_WITH_PID), and so must
its evaluation, which follows the bag list in the root namespace in its own session (it
watches the script's pid, --writer-pid). Needs
root and network namespaces (skipped otherwise); 3-5 min on the loaded 2-core host.
"""

import json
import os
import re
import signal
import subprocess
import time

import pytest
from conftest import REPO_ROOT, processes_with
from namespace_hosts import (
    bag_audit,
    equal_leaves,
    evaluation_rows,
    far_apart,
    links_in_root,
    marked_env,
    missing_from,
    namespaces,
    run_script,
    skip_without_namespaces,
)

REPRODUCE = str(REPO_ROOT / "scripts" / "reproduce.sh")
JOBS = ["--only", "fixed_training,online"]
SCRIPT_TIMEOUT = 600  # s; a run takes ~80 s on the loaded host
TOLERANCE = 1e-9  # m and rad; see the module docstring
LIVE_RESULTS = ("graph_a/fixed_training/results.json", "graph_b/online/results.json")
JOB_BAGS = ("graph_a/fixed_training/bag", "graph_b/online/bag")


def _hosts_of(log: str) -> str:
    """The prefix of the hosts a reproduce.sh --hosts run made (``pl<PID>-``), from its log."""
    return re.search(r"host pairs (pl[0-9]+-)sim1", log).group(1)


def _commands_on(namespace: str) -> str:
    pids = subprocess.run(["ip", "netns", "pids", namespace], capture_output=True,
                          text=True).stdout.split()
    lines = []
    for pid in pids:
        try:
            lines.append(open(f"/proc/{pid}/cmdline", "rb").read().replace(b"\0", b" ").decode())
        except OSError:
            continue
    return "\n".join(lines)


def _kill_mid_experiment(out, log, env, marker) -> str:
    """Start reproduce.sh --hosts 2, SIGKILL its process group once both pairs' simulators and
    models run on their hosts; returns the prefix of the hosts it leaves."""
    with open(log, "wb") as handle:
        script = subprocess.Popen([REPRODUCE, "--out", str(out), "--hosts", "2", *JOBS], env=env,
                                  stdout=handle, stderr=subprocess.STDOUT, start_new_session=True)
    prefix = f"pl{script.pid}-"
    deadline = time.monotonic() + 180
    while not all("sim_node" in _commands_on(f"{prefix}sim{pair}") and
                  "model_node" in _commands_on(f"{prefix}model{pair}") for pair in (1, 2)):
        assert script.poll() is None and time.monotonic() < deadline, log.read_text()
        time.sleep(0.2)
    os.killpg(script.pid, signal.SIGKILL)
    script.wait(timeout=60)
    # The evaluation in the root namespace (if it had started) sees the script gone within
    # its 0.2 s poll; 60 s leave room for its worker pool to stop on the loaded host.
    deadline = time.monotonic() + 60
    while (followers := _followers(marker)) and time.monotonic() < deadline:
        time.sleep(0.2)
    for pid in followers:
        os.kill(pid, signal.SIGKILL)
    assert followers == [], "evaluate --follow kept running after its script was killed"
    return prefix


def _followers(marker) -> list[int]:
    pids = []
    for pid in processes_with(marker):
        try:
            if b"--follow" in open(f"/proc/{pid}/cmdline", "rb").read():
                pids.append(pid)
        except OSError:
            continue
    return pids


@pytest.mark.timeout(3 * SCRIPT_TIMEOUT)
def test_reproduce_on_two_host_pairs_gives_the_single_host_results(tmp_path):
    skip_without_namespaces()
    env_killed, marker_killed = marked_env()
    killed = _kill_mid_experiment(tmp_path / "killed", tmp_path / "killed.log", env_killed,
                                  marker_killed)
    assert namespaces(killed), "the killed run must leave its hosts for the check"

    # Right after the kill, so that the killed run's hosts are still there when it starts
    # (any later multihost.sh or reproduce.sh --hosts on the machine would remove them).
    env, marker = marked_env()
    single_log, hosts_log = tmp_path / "single.log", tmp_path / "hosts.log"
    assert run_script([REPRODUCE, "--out", str(tmp_path / "hosts"), "--hosts", "2", *JOBS], env,
                      hosts_log, SCRIPT_TIMEOUT) == 0, hosts_log.read_text()
    log = hosts_log.read_text()
    assert f"removing the test hosts of an earlier run: {killed}" in log, log
    # Nothing is left: no namespace of either --hosts run, no root link, no process.
    assert namespaces(killed) == [] and namespaces(_hosts_of(log)) == []
    assert links_in_root() == []
    assert processes_with(marker) == [] and processes_with(marker_killed) == []
    assert run_script([REPRODUCE, "--out", str(tmp_path / "single"), *JOBS], env, single_log,
                      SCRIPT_TIMEOUT) == 0, single_log.read_text()

    # Every bag is complete: no prediction or command missing (the model node's publishers
    # keep 1,000 samples and repair within a 100 ms heartbeat; with 100 samples and the 3 s
    # default a --hosts bag missed 1-4 commands and predictions in 2 of 4 loaded runs, and
    # this test compared the evaluations only where none was missing).
    missing = {f"{side}/{bag}": missing_from(bag_audit(tmp_path / side / bag))
               for side in ("single", "hosts") for bag in JOB_BAGS}
    print(f"predictions and commands missing: {missing}")
    assert not any(missing.values()), missing
    results = {side: evaluation_rows(tmp_path / side / "report") for side in ("single", "hosts")}
    assert len(results["single"]) > 0
    assert far_apart(results["hosts"], results["single"], TOLERANCE) == {}
    identical, leaves = equal_leaves(results["hosts"], results["single"])
    print(f"report/results.json: {identical} of {leaves} values bit-identical")
    for result in LIVE_RESULTS:
        single = json.loads((tmp_path / "single" / result).read_text())["points"]
        hosts = json.loads((tmp_path / "hosts" / result).read_text())["points"]
        assert len(single) > 0
        assert far_apart(hosts, single, TOLERANCE) == {}, result
        identical, leaves = equal_leaves(hosts, single)
        print(f"{result}: {identical} of {leaves} values bit-identical")

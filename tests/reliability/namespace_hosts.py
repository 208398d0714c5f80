"""Helpers of the tests that run scripts on test hosts made of network namespaces
(scripts/multihost.sh, scripts/reproduce.sh --hosts): what is left on the machine, the
scripts' runs with a marker in their environment, and result files compared within a
tolerance."""

import json
import math
import os
import subprocess
import sys
import uuid

import pytest
from conftest import REPO_ROOT

sys.path.insert(0, str(REPO_ROOT / "scripts" / "lib"))
import multihost_audit  # noqa: E402


def namespaces(prefix: str) -> list[str]:
    """Network namespaces whose name starts with ``prefix``."""
    listing = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout
    return [line.split()[0] for line in listing.splitlines() if line.startswith(prefix)]


def links_in_root() -> list[str]:
    """Links of the root namespace that a test host could have left (pl-*, plr*, veth*)."""
    listing = subprocess.run(["ip", "-o", "link", "show"], capture_output=True, text=True).stdout
    return [line.split(": ")[1].split("@")[0] for line in listing.splitlines()
            if line.split(": ")[1].startswith(("pl-", "plr", "veth"))]


def skip_without_namespaces():
    if os.geteuid() != 0:
        pytest.skip("network namespaces need root")
    probe = f"pl-probe-{os.getpid()}"
    made = subprocess.run(["ip", "netns", "add", probe], capture_output=True, text=True)
    if made.returncode != 0:
        pytest.skip(f"cannot create a network namespace: {made.stderr.strip()}")
    subprocess.run(["ip", "netns", "del", probe], check=True)


def marked_env() -> tuple[dict, str]:
    """An environment with a unique marker, and the marker (conftest.processes_with)."""
    marker = uuid.uuid4().hex
    return dict(os.environ, PUSHLEARN_HOSTS_TEST=marker), f"PUSHLEARN_HOSTS_TEST={marker}"


def run_script(args, env, log, timeout: float) -> int:
    with open(log, "wb") as out:
        return subprocess.run(args, env=env, stdout=out, stderr=subprocess.STDOUT,
                              timeout=timeout).returncode


def numbers(value, path="") -> dict:
    """Flatten nested dicts/lists into {path: number, or the str/bool/None leaf}."""
    if isinstance(value, dict):
        return {key: number for name, item in value.items()
                for key, number in numbers(item, f"{path}/{name}").items()}
    if isinstance(value, list):
        return {key: number for i, item in enumerate(value)
                for key, number in numbers(item, f"{path}/{i}").items()}
    if isinstance(value, bool | str) or value is None:
        return {path: value}
    return {path: float(value)}


def far_apart(actual, expected, tolerance: float) -> dict:
    """{path: (actual, expected)} of the leaves that differ by more than ``tolerance``
    (absolute; strings, booleans and None must be equal); the key sets must be equal."""
    actual, expected = numbers(actual), numbers(expected)
    assert actual.keys() == expected.keys()
    return {key: (actual[key], expected[key]) for key in expected
            if actual[key] != expected[key] and not (
                isinstance(expected[key], float) and
                math.isclose(actual[key], expected[key], rel_tol=0, abs_tol=tolerance))}


def equal_leaves(actual, expected) -> tuple[int, int]:
    """(leaves bit-identical, leaves) of two result files of the same shape."""
    actual, expected = numbers(actual), numbers(expected)
    return sum(actual[key] == expected[key] for key in expected), len(expected)


def evaluation_rows(report_dir) -> list[dict]:
    """The offline evaluation's result rows (scripts/evaluate.sh's results.json: experiment,
    kind, preset, n, metrics; not the model label, which names the bag's directory)."""
    results = json.loads((report_dir / "results.json").read_text())["results"]
    return [{key: row[key] for key in ("experiment", "kind", "preset", "n", "metrics")}
            for row in results]


def bag_audit(bag) -> dict:
    """scripts/lib/multihost_audit.py's figures of a bag (as in multihost.json); its
    "predictions": count, missing (answered frames without a prediction in the bag), other,
    repeated."""
    return multihost_audit.audit(bag, [])


def missing_from(audit: dict) -> int:
    """Answered frames without their prediction plus the actuator commands the recorder
    counted missing (its sequence-number gaps; none counted where it could not count them:
    several publishers, or an older bag), from an audit: the offline evaluation reads both
    from the bag, so a bag with either missing evaluates otherwise than a complete one."""
    commands = audit["commands"]["recorder_missing"]
    return audit["predictions"]["missing"] + (int(commands) if commands.isdigit() else 0)

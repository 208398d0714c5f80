"""What a recorded experiment shows about its graph and the faults injected into it.

    python multihost_audit.py BAG [--faults FILE] [--captures ROOT SWITCH] --out FILE

Reads the bag once and writes JSON with
- ``topics``: messages per topic;
- ``world_states``: count, ``applied_status`` by name (of the experiment's runs, and apart
  of run 0, the simulator's run before the runner's first reset), frames missing within runs
  (gaps in the frame counter) and repeated frames, what the recorder counted
  (``metadata.yaml``);
- ``model_status``: the model node's last counters in the bag (learned, not_applied, ...);
- ``predictions``: predictions in the bag, answered frames without one (a prediction lost on
  its way to the recorder: counted, not hidden), predictions of no answered frame, repeated,
  and the recorder's own count of missing ones (gaps in the model's sequence numbers,
  ``metadata.yaml``);
- ``faults``: for each fault of FILE (lines ``NAME START END``, wall-clock seconds since the
  epoch, as the multi-host script writes them), the world states the recorder logged while
  it lasted, the longest pause between two world states that overlaps it, the time from
  its end to the next world state, and the frame rate while it lasted;
- ``lockstep``: world states per second over the recording, the longest gap between two
  world states of runs 1..;
- ``rtps`` (with ``--captures``, two files of rtps_count.py: one run in the root namespace,
  one in the switch namespace): the graph's RTPS packets seen in the root namespace (sent by
  a participant whose packets also crossed the switch; must be 0: nothing of the graph left
  the test hosts), by interface; packets of the graph's domain id from other participants
  there (another process on the root loopback that uses the same id: not the graph's); and
  the graph's packets on the switch (must be > 0: the control that the capture sees the
  graph's traffic at all); and whether each capture saw its own control packet (must).
Exits 1 when a capture finds the graph's packets in the root namespace, none on the switch,
or missed its control packet.
The bag's log times are the recorder's receive times on the system clock, the clock of the
fault file (all hosts are namespaces of one machine).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter, defaultdict

from pushlearn_bag.metadata import SEQUENCE_ACCOUNTING_PREFIX
from pushlearn_bag.reader import bag_info, read_messages

APPLIED_NAMES = {0: "UNKNOWN", 1: "NONE", 2: "ANSWERED", 3: "CAPPED", 4: "TIMED_OUT",
                 5: "UNSUPPORTED", 6: "NON_FINITE", 7: "RESTORED"}
STATUS_COUNTERS = ("learned", "not_applied", "capped", "other_action", "rejected", "predicted")


def frame_gaps(frames_by_run: dict[int, list[int]]) -> tuple[int, int]:
    """(missing, repeated) frames over all runs: a run's frames should be 0..last, once each."""
    missing = repeated = 0
    for frames in frames_by_run.values():
        distinct = set(frames)
        repeated += len(frames) - len(distinct)
        missing += max(distinct) + 1 - len(distinct)
    return missing, repeated


def fault_figures(times: list[float], start: float, end: float) -> dict:
    """World-state arrivals (sorted wall-clock times) around one fault [start, end]."""
    during = [t for t in times if start <= t <= end]
    after = [t for t in times if t > end]
    longest = 0.0
    for before, nxt in zip(times, times[1:], strict=False):
        if nxt >= start and before <= end:
            longest = max(longest, nxt - before)
    return {"duration_s": round(end - start, 3), "world_states_during": len(during),
            "frames_per_s_during": round(len(during) / (end - start), 1),
            "longest_pause_s": round(longest, 3),
            "resumed_after_end_s": round(after[0] - end, 3) if after else None}


def audit(bag, faults) -> dict:
    topics = Counter()
    applied = Counter()
    applied_run_0 = Counter()
    frames_by_run = defaultdict(list)
    times = []
    run_times = []  # of runs 1..
    answered, predicted = set(), Counter()  # (run, frame) stepped with the model's command
    last_status = {}
    for m in read_messages(bag):
        topics[m.topic] += 1
        if m.topic == "/world_state":
            name = APPLIED_NAMES.get(m.message.applied_status, str(m.message.applied_status))
            (applied_run_0 if m.message.run == 0 else applied)[name] += 1
            frames_by_run[m.message.run].append(m.message.frame)
            times.append(m.log_time_ns * 1e-9)
            if m.message.run != 0:
                run_times.append(times[-1])
            if name == "ANSWERED":
                answered.add((m.message.run, m.message.frame))
        elif m.topic == "/prediction":
            predicted[(m.message.run, m.message.frame)] += 1
        elif m.topic == "/model_status":
            last_status = json.loads(m.message.data)
    missing, repeated = frame_gaps(frames_by_run)
    times.sort()
    custom = bag_info(bag).custom_data
    result = {
        "topics": dict(sorted(topics.items())),
        "world_states": {"count": len(times), "applied_status": dict(sorted(applied.items())),
                         "applied_status_run_0": dict(sorted(applied_run_0.items())),
                         "frames_missing": missing, "frames_repeated": repeated,
                         "recorder_frames_missing": int(custom.get("pushlearn.frames_missing", -1)),
                         "recorder_samples_lost": int(custom.get("pushlearn.samples_lost", -1))},
        "model_status": {key: last_status.get(key) for key in STATUS_COUNTERS},
        "predictions": {**prediction_figures(answered, predicted), "recorder_missing": custom.get(
            f"{SEQUENCE_ACCOUNTING_PREFIX}/prediction", "not recorded")},
        "commands": {"recorder_missing": custom.get(
            f"{SEQUENCE_ACCOUNTING_PREFIX}/actuator_command", "not recorded")},
        "faults": {name: fault_figures(times, start, end) for name, start, end in faults},
    }
    if len(times) > 1:
        result["lockstep"] = lockstep_figures(times, sorted(run_times))
    return result


def prediction_figures(answered: set, predicted: Counter) -> dict:
    """The model node predicts every frame it answers (world state k+1 from k and the
    command): ``missing`` counts the answered frames (run, frame) without a prediction of
    them in the bag, ``other`` the predictions of no answered frame, ``repeated`` the second
    and later predictions of one frame."""
    return {"count": sum(predicted.values()), "missing": len(answered - predicted.keys()),
            "other": sum(n for key, n in predicted.items() if key not in answered),
            "repeated": sum(n - 1 for n in predicted.values())}


def lockstep_figures(times: list[float], run_times: list[float]) -> dict:
    """World states per second over the recording (sorted wall-clock arrival times, two or
    more) and the longest gap between two world states of the experiment's runs (run_times:
    those of runs 1.., sorted; run 0 waits for the runner's discovery): without faults, the
    reference for a fault's pause (resets between runs, a loaded machine)."""
    gaps = [later - earlier for earlier, later in zip(run_times, run_times[1:], strict=False)]
    return {"frames_per_s": round((len(times) - 1) / (times[-1] - times[0]), 1),
            "longest_pause_in_runs_s": round(max(gaps), 3) if gaps else None}


def rtps_figures(root_file, switch_file) -> dict:
    with open(root_file) as root, open(switch_file) as switch:
        root, switch = json.load(root), json.load(switch)

    graph = set(switch["senders"])
    by_interface = Counter()
    for sender, counts in root["senders"].items():
        if sender in graph:
            by_interface.update(counts)
    domain_in_root = sum(counts["domain"] for counts in root["interfaces"].values())
    return {"domain": root["domain"], "root_packets": sum(by_interface.values()),
            "root_by_interface": dict(by_interface), "root_frames_seen": root["frames_seen"],
            "root_same_domain_other_senders": domain_in_root - sum(by_interface.values()),
            "graph_participants": len(graph),
            "switch_packets": sum(c["domain"] for c in switch["interfaces"].values()),
            "controls_seen": {"root": root["control"], "switch": switch["control"]}}


def read_faults(path) -> list[tuple[str, float, float]]:
    faults = []
    with open(path) as lines:
        for line in lines:
            name, start, end = line.split()
            faults.append((name, float(start), float(end)))
    return faults


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bag")
    parser.add_argument("--faults")
    parser.add_argument("--captures", nargs=2, metavar=("ROOT", "SWITCH"))
    parser.add_argument("--out", required=True)
    args = parser.parse_args(argv)
    result = audit(args.bag, read_faults(args.faults) if args.faults else [])
    if args.captures:
        result["rtps"] = rtps_figures(*args.captures)
    with open(args.out, "w") as out:
        json.dump(result, out, indent=1)
    print(json.dumps({key: result[key] for key in ("world_states", "model_status", "predictions")}))
    for name, figures in result["faults"].items():
        print(f"{name}: {json.dumps(figures)}")
    rtps = result.get("rtps")
    if rtps is None:
        return 0
    print(f"RTPS packets of the graph ({rtps['graph_participants']} participants, domain "
          f"{rtps['domain']}): {rtps['root_packets']} in the root namespace "
          f"({rtps['root_frames_seen']} frames captured there, control packet seen "
          f"{rtps['controls_seen']['root']} times; "
          f"{rtps['root_same_domain_other_senders']} of other senders with the same domain id), "
          f"{rtps['switch_packets']} on the test network's switch")
    problems = [problem for problem, found in (
        ("the graph's packets reached the root namespace", rtps["root_packets"]),
        ("the switch capture saw none of the graph's packets", not rtps["switch_packets"]),
        ("a capture missed its own control packet", not all(rtps["controls_seen"].values())))
        if found]
    for problem in problems:
        print(f"error: {problem}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())

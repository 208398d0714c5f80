#!/usr/bin/env python3
"""Run every pushlearn benchmark, print one table and write ``DIR/results.json``.

Each row: what was measured, our figure, the reference figure measured in the same run,
their ratio (ours / reference), the target (issues 3, 4, 5, 7, 8) and whether it is met.
The pieces are the scripts beside this one, each run as its own process writing JSON into
DIR (its output in DIR/<piece>.log):

    sim         bench_sim.py         physics core vs bare PyBullet; lock-step vs raw DDS
    model_cost  bench_model_cost.py  gating / interaction after 1, 10, 30 runs vs the
                                     nearest-neighbour baseline; 1-50 objects
    aitm        bench_aitm.py        AITM update / query cost at 100 ... 30,000 nodes
    recorder    bench_recorder.py    recorder messages/s and MB/s, drops
    graph       bench_graph.py       whole graph frames/s, demo.sh (and reproduce.sh) wall time

Usage (scripts/bench.sh does the setup):
    python scripts/bench/bench_report.py --out DIR [--quick] [--full [--reproduce-limit S]]
                                         [--only sim,aitm]
    python scripts/bench/bench_report.py --render DIR/results.json   # Markdown table
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
PIECES = ("sim", "model_cost", "aitm", "recorder", "graph")
# piece -> (script, arguments of a measurement, arguments of a quick tooling check)
SETTINGS = {
    "sim": ("bench_sim.py", ["--frames", "1000", "--repeats", "5"],
            ["--frames", "300", "--repeats", "2"]),
    # five timing runs: a p99 over 750 frames (over one run's 150 frames it is the second
    # slowest frame)
    "model_cost": ("bench_model_cost.py", ["--repeats", "5", "--timing-runs", "5",
                                           "--scale-frames", "500"],
                   ["--repeats", "1", "--timing-runs", "1", "--objects", "1", "5",
                    "--scale-frames", "200"]),
    "aitm": ("bench_aitm.py", ["--repetitions", "5", "--calls", "400"],
             ["--repetitions", "1", "--calls", "100"]),
    "recorder": ("bench_recorder.py", ["--seconds", "5"], ["--seconds", "2"]),
    "graph": ("bench_graph.py", ["--frames", "1000", "--repeats", "5", "--demo-repeats", "3"],
              ["--frames", "300", "--repeats", "2", "--skip-demo"]),
}
GATING_P99_TARGET_MS = 0.25  # issue 4 / 8, after 30 training runs
FRAME_BUDGET_MS = 10.0  # one 100 Hz control frame (issue 7: keep up with 100 Hz)
GRAPH_TARGET_FPS = 1000.0  # issues 3 and 8: >= 10x real time
DEMO_TARGET_S = 120.0  # issue 7
REPRODUCE_TARGET_S, REPRODUCE_STRETCH_S = 360.0, 180.0  # issues 7 and 8
MODEL_ROWS = ("gating/default", "gating/thesis", "interaction/default", "interaction/thesis")
AITM_SIZES = (100, 1_000, 10_000, 30_000)


# ---------------------------------------------------------------- running the pieces
def run_piece(name: str, out: Path, quick: bool, full: bool,
              reproduce_limit: float) -> dict | None:
    script, normal, short = SETTINGS[name]
    argv = [sys.executable, str(HERE / script), *(short if quick else normal),
            "--out", str(out / f"{name}.json")]
    if name == "graph" and full:
        argv += ["--full", "--reproduce-limit", f"{reproduce_limit:g}"]
    log = out / f"{name}.log"
    print(f"[bench] {name}: {' '.join(argv[1:])} (log: {log})", file=sys.stderr, flush=True)
    started = time.monotonic()
    with open(log, "wb") as handle:
        code = subprocess.call(argv, stdout=handle, stderr=subprocess.STDOUT, cwd=ROOT)
    elapsed = time.monotonic() - started
    if code != 0:
        print(f"[bench] {name} failed with status {code} after {elapsed:.0f} s; last lines "
              f"of {log}:", file=sys.stderr)
        print("\n".join(log.read_text(errors="replace").splitlines()[-10:]), file=sys.stderr)
        return None
    print(f"[bench] {name} done in {elapsed:.0f} s", file=sys.stderr, flush=True)
    data = json.loads((out / f"{name}.json").read_text())
    return {"data": data, "seconds": round(elapsed, 1), "argv": argv[1:]}


def git(*args: str) -> str:
    try:
        return subprocess.run(["git", *args], capture_output=True, text=True, check=True,
                              cwd=ROOT).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ""


def machine() -> dict:
    model = ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"platform": platform.platform(), "python": platform.python_version(),
            "cpus": os.cpu_count(), "cpu_model": model}


# ---------------------------------------------------------------- rows
def row(section, what, ours, reference, ratio, target="", met=None, unit="") -> dict:
    """One table row; ``ours``/``reference``/``ratio`` are numbers or (median, p99) pairs."""
    return {"section": section, "what": what, "unit": unit, "ours": ours,
            "reference": reference, "ratio": ratio, "target": target, "met": met}


def _ratio(a, b):
    if isinstance(a, (list, tuple)):
        return [_ratio(x, y) for x, y in zip(a, b, strict=True)]
    return a / b if b else math.nan


def sim_rows(sim: dict) -> list:
    core, dds = sim["core"], sim["dds"]
    ratio = _ratio(core["core_frames_per_s"], core["bare_pybullet_frames_per_s"])
    lock = dds["lockstep_frames_per_s"]
    return [
        row("physics core", f"simulator core, {core['scenario']} scene (vs bare PyBullet)",
            core["core_frames_per_s"], core["bare_pybullet_frames_per_s"], ratio,
            "ratio >= 0.5", ratio >= 0.5, "frames/s"),
        row("lock-step loop", "sim_node <-> trivial controller through DDS (vs raw DDS "
            "round trips, same message)", lock, dds["raw_round_trips_per_s"],
            _ratio(lock, dds["raw_round_trips_per_s"]), ">= 1000 frames/s",
            lock >= GRAPH_TARGET_FPS, "frames/s"),
    ]


def model_cost_rows(data: dict) -> list:
    baseline = data["baseline"]
    by_key = {(r["model"], r["n"]): r for r in data["training"]}
    rows = []
    for label in MODEL_ROWS:
        for n in sorted({n for m, n in by_key if m == label}):
            ours, ref = by_key[(label, n)], by_key.get((baseline, n))
            if ref is None:
                continue
            cost = [ours["cost"]["wall_median_ms"], ours["cost"]["wall_p99_ms"]]
            ref_cost = [ref["cost"]["wall_median_ms"], ref["cost"]["wall_p99_ms"]]
            acc = [ours["position_error_m"], ours["orientation_error_rad"]]
            ref_acc = [ref["position_error_m"], ref["orientation_error_rad"]]
            target, met, acc_target, acc_met = "", None, "", None
            if label == "gating/default" and n == 30:
                target = f"p99 <= {GATING_P99_TARGET_MS} ms and < baseline"
                met = cost[1] <= GATING_P99_TARGET_MS and cost[1] < ref_cost[1]
                acc_target = "<= baseline"
                acc_met = acc[0] <= ref_acc[0] and acc[1] <= ref_acc[1]
            rows.append(row("model core", f"{label} after {n} runs: learn + predict per frame "
                            "(vs nearest neighbour, same stream)", cost, ref_cost,
                            _ratio(cost, ref_cost), target, met, "ms median / p99"))
            rows.append(row("model core", f"{label} after {n} runs: block error over the 21 "
                            "test runs (vs nearest neighbour)", acc, ref_acc,
                            _ratio(acc, ref_acc), acc_target, acc_met, "m / rad"))
            if label == "gating/default" and n == 30:
                cpu = [ours["cost"]["cpu_median_ms"], ours["cost"]["cpu_p99_ms"]]
                ref_cpu = [ref["cost"]["cpu_median_ms"], ref["cost"]["cpu_p99_ms"]]
                rows.append(row("model core", f"{label} after {n} runs: thread CPU time per "
                                "frame (vs nearest neighbour)", cpu, ref_cpu,
                                _ratio(cpu, ref_cpu), f"p99 <= {GATING_P99_TARGET_MS} ms",
                                cpu[1] <= GATING_P99_TARGET_MS, "ms median / p99"))
    return rows


def aitm_rows(data: dict) -> list:
    by_key = {(r["variant"], r["nodes"]): r for r in data["results"]}
    rows = []
    for op in ("predict", "learn"):
        for size in AITM_SIZES:
            ours, ref = by_key.get(("default", size)), by_key.get(("default, brute force", size))
            if ours is None or ref is None:
                continue
            pair = [ours[op]["median_us"], ours[op]["p99_us"]]
            ref_pair = [ref[op]["median_us"], ref[op]["p99_us"]]
            name = "query" if op == "predict" else "update"
            rows.append(row("model core", f"AITM {name} at {size:,} nodes (default; vs brute "
                            "force search)", pair, ref_pair, _ratio(pair, ref_pair), "", None,
                            "µs median / p99"))
    small, large = by_key.get(("default", 1_000)), by_key.get(("default", 10_000))
    if small and large:
        growth = _ratio(large["predict"]["median_us"], small["predict"]["median_us"])
        rows.append(row("model core", "AITM query growth 1,000 -> 10,000 nodes (vs 10x, "
                        "linear)", growth, 10.0, _ratio(growth, 10.0), "< 10 (sublinear)",
                        growth < 10.0, "x"))
    return rows


RECORDED_TOPICS = ("world_state", "actuator_command", "prediction")


def _missing_row(condition: str, recorded: dict) -> dict:
    """World states, commands and predictions of the driven frames missing from the bag."""
    if "actuator_command_expected" not in recorded:  # figures from before the three topics
        missing = recorded["missing_world_states"]
        expected = recorded["world_states"] + missing
    else:
        missing = sum(recorded[f"missing_{t}"] for t in RECORDED_TOPICS)
        expected = sum(recorded[f"{t}_expected"] for t in RECORDED_TOPICS)
    return row("end to end", f"whole graph ({condition}): world states, commands and "
               "predictions missing from the bag (vs expected)", missing, expected,
               _ratio(missing, expected), "0", missing == 0, "messages")


def graph_rows(data: dict) -> list:
    lock = data["lockstep"]
    fps, ref = lock["whole_graph_frames_per_s"], lock["sim_controller_frames_per_s"]
    rows = [
        row("end to end", "whole graph in lock-step: sim + gating model + recorder (vs "
            "sim_node <-> trivial controller)", fps, ref, _ratio(fps, ref), ">= 1000 frames/s",
            fps >= GRAPH_TARGET_FPS, "frames/s"),
        _missing_row("quiet machine", lock["recorded"]),
    ]
    if lock.get("loaded"):
        loaded = lock["loaded"]
        rows.append(_missing_row(f"{loaded['busy_loops']} busy loops beside it, load average "
                                 f"{loaded['load_average']:.1f}", loaded["recorded"]))
    if "cpu_us_per_frame" in lock:
        cpu = sum(lock["cpu_us_per_frame"].values())
        ref_cpu = sum(lock["sim_controller_cpu_us_per_frame"].values())
        parts = ", ".join(f"{k} {v:.0f}" for k, v in lock["cpu_us_per_frame"].items())
        rows.append(row("end to end", f"whole graph: CPU time per frame ({parts}; vs sim_node "
                        "+ trivial controller)", cpu, ref_cpu, _ratio(cpu, ref_cpu), "", None,
                        "µs"))
    for name, target in (("demo", DEMO_TARGET_S), ("reproduce", REPRODUCE_TARGET_S)):
        if name not in data:
            continue
        job = data[name]
        text = f"<= {target:.0f} s" + (f" (stretch {REPRODUCE_STRETCH_S:.0f} s)"
                                        if name == "reproduce" else "")
        if not job.get("finished", True):
            rows.append(row("end to end", f"{name}.sh wall time: stopped unfinished",
                            job["stopped_after_s"], None, None, text, False, "s"))
        else:
            rows.append(row("end to end", f"{name}.sh wall time (vs in-process harness, "
                            "same protocol and evaluation)", job["graph_s"],
                            job["inprocess_s"], _ratio(job["graph_s"], job["inprocess_s"]),
                            text, job["graph_s"] <= target, "s"))
    return rows


def scale_rows(data: dict) -> list:
    rows = []
    scale = data.get("scale", [])
    for entry in scale:
        sim = entry["sim"]
        ratio = _ratio(sim["core_frames_per_s"], sim["bare_pybullet_frames_per_s"])
        rows.append(row("scale", f"simulator core, {entry['objects']} cube(s) (vs bare "
                        "PyBullet)", sim["core_frames_per_s"],
                        sim["bare_pybullet_frames_per_s"], ratio, "ratio >= 0.5", ratio >= 0.5,
                        "frames/s"))
    for entry in scale:
        models = entry["models"]
        ours, ref = models.get("gating/default"), models.get(data["baseline"])
        if ours is None or ref is None:
            continue
        pair = [ours["wall_median_ms"], ours["wall_p99_ms"]]
        ref_pair = [ref["wall_median_ms"], ref["wall_p99_ms"]]
        rows.append(row("scale", f"gating/default per frame, {entry['objects']} cube(s) (vs "
                        "nearest neighbour)", pair, ref_pair, _ratio(pair, ref_pair),
                        f"p99 <= {FRAME_BUDGET_MS:g} ms (100 Hz)",
                        pair[1] <= FRAME_BUDGET_MS, "ms median / p99"))
    return rows


def recorder_rows(runs: list) -> list:
    rows = []
    for run in runs:
        label = ("1,000 frames/s" if run["run"] == "fixed_rate" else "as fast as published")
        published = run["published"] / run["seconds"]
        rows.append(row("recorder", f"recorder, push traffic at {label}: messages/s recorded "
                        "(vs published)", run["messages_per_s"], published,
                        _ratio(run["messages_per_s"], published), "0 dropped",
                        run["dropped"] == 0, "msgs/s"))
        rows.append(row("recorder", f"recorder, push traffic at {label}: MB/s written (vs "
                        "message payload MB/s)", run["mb_per_s"], run["payload_mb_per_s"],
                        _ratio(run["mb_per_s"], run["payload_mb_per_s"]), "", None, "MB/s"))
    return rows


ROW_BUILDERS = {"sim": sim_rows, "model_cost": lambda d: model_cost_rows(d) + scale_rows(d),
                "aitm": aitm_rows, "recorder": recorder_rows, "graph": graph_rows}
SECTION_ORDER = ("physics core", "lock-step loop", "model core", "end to end", "scale",
                 "recorder")


def build_rows(pieces: dict) -> list:
    rows = []
    for name, piece in pieces.items():
        if piece is not None:
            rows += ROW_BUILDERS[name](piece["data"])
    return sorted(rows, key=lambda r: SECTION_ORDER.index(r["section"]))


# ---------------------------------------------------------------- rendering
def fmt(value) -> str:
    if value is None:
        return ""
    if isinstance(value, (list, tuple)):
        return " / ".join(fmt(v) for v in value)
    if isinstance(value, float) and not math.isfinite(value):
        return "n/a"
    magnitude = abs(value)
    if isinstance(value, int) or magnitude >= 100:
        return f"{value:,.0f}"
    if magnitude >= 10:
        return f"{value:.1f}"
    if magnitude >= 0.1:
        return f"{value:.2f}"
    return f"{value:.3g}"


def met_text(met) -> str:
    return "" if met is None else ("yes" if met else "NO")


def markdown_table(rows: list) -> str:
    lines = ["| what | unit | ours | reference (same run) | ratio | target | met? |",
             "|---|---|---:|---:|---:|---|---|"]
    section = None
    for r in rows:
        if r["section"] != section:
            section = r["section"]
            lines.append(f"| **{section}** | | | | | | |")
        lines.append(f"| {r['what']} | {r['unit']} | {fmt(r['ours'])} | "
                     f"{fmt(r['reference'])} | {fmt(r['ratio'])} | {r['target']} | "
                     f"{met_text(r['met'])} |")
    return "\n".join(lines)


def text_table(rows: list) -> str:
    width = max(len(r["what"]) for r in rows) if rows else 20
    header = (f"{'what':{width}s}  {'unit':16s} {'ours':>17s} {'reference':>17s} "
              f"{'ratio':>13s}  {'target':32s} met?")
    lines = [header, "-" * len(header)]
    section = None
    for r in rows:
        if r["section"] != section:
            section = r["section"]
            lines.append(f"[{section}]")
        lines.append(f"{r['what']:{width}s}  {r['unit']:16s} {fmt(r['ours']):>17s} "
                     f"{fmt(r['reference']):>17s} {fmt(r['ratio']):>13s}  "
                     f"{r['target']:32s} {met_text(r['met'])}")
    return "\n".join(lines)


def render(results: dict) -> str:
    meta = results["meta"]
    load = meta["load_average"]
    head = (f"commit {meta['commit']} ({meta['describe']}), {meta['date']}, "
            f"{meta['machine']['cpus']} CPUs ({meta['machine']['cpu_model']}), load average "
            f"(1 min) {load['start']:.2f} at start, {load['end']:.2f} at end; "
            f"{'quick settings' if meta['quick'] else 'measurement settings'}"
            f"{', with reproduce.sh' if meta['full'] else ''}")
    return head + "\n\n" + markdown_table(results["rows"])


# ---------------------------------------------------------------- main
def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="output directory (results.json, logs)")
    parser.add_argument("--quick", action="store_true",
                        help="short settings, to check the tooling (not for reporting)")
    parser.add_argument("--full", action="store_true", help="also time scripts/reproduce.sh")
    parser.add_argument("--reproduce-limit", type=float, default=1800.0,
                        help="stop reproduce.sh after this many seconds (reported unfinished)")
    parser.add_argument("--only", default=",".join(PIECES),
                        help=f"comma-separated pieces to run (default: {','.join(PIECES)})")
    parser.add_argument("--render", type=Path,
                        help="print the Markdown table of an existing results.json and exit")
    args = parser.parse_args(argv)
    if args.render:
        print(render(json.loads(args.render.read_text())))
        return 0
    if args.out is None:
        parser.error("--out is required (or --render FILE)")
    only = [p for p in args.only.split(",") if p]
    unknown = sorted(set(only) - set(PIECES))
    if unknown:
        parser.error(f"unknown piece(s) {', '.join(unknown)} (known: {', '.join(PIECES)})")
    args.out.mkdir(parents=True, exist_ok=True)
    meta = {"commit": git("rev-parse", "HEAD"), "describe": git("describe", "--always",
                                                                "--dirty"),
            "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "machine": machine(), "quick": args.quick, "full": args.full,
            "load_average": {"start": os.getloadavg()[0]}}
    pieces = {name: run_piece(name, args.out, args.quick, args.full, args.reproduce_limit)
              for name in PIECES if name in only}
    meta["load_average"]["end"] = os.getloadavg()[0]
    meta["failed"] = [name for name, piece in pieces.items() if piece is None]
    results = {"meta": meta, "rows": build_rows(pieces), "pieces": pieces}
    (args.out / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    print(text_table(results["rows"]))
    print(f"\nload average {meta['load_average']['start']:.2f} -> "
          f"{meta['load_average']['end']:.2f} on {meta['machine']['cpus']} CPUs; "
          f"written to {args.out / 'results.json'}")
    if meta["failed"]:
        print(f"failed pieces: {', '.join(meta['failed'])} (see their logs in {args.out})",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

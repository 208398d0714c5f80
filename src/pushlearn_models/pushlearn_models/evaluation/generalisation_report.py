"""``results.json``, ``report.md`` and the edge-contact figure of the generalisation suite
(``evaluation.generalisation_run``): per condition every model beside the nearest-neighbour
baseline with the paired per-fold differences, then move to target and the goals."""

from __future__ import annotations

import math
from pathlib import Path

from .generalisation_run import GOAL_FRAMES, GOAL_MIRROR_SHARE
from .offline import BASELINE
from .report import _pyplot, _save, _strict_json


def _num(value, digits: int = 4) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "–"
    return f"{value:.{digits}f}"


def _diff(summary: dict, quantity: str) -> str:
    paired = summary.get("vs_baseline", {}).get(quantity)
    if paired is None:
        return "–"
    return (f"{paired['mean']:+.4f} ({paired['folds_not_worse']}/"
            f"{len(paired['per_fold'])})")


def push_table(row: dict) -> list[str]:
    """One condition: N = 5 / 30 errors, paired differences to the baseline, nodes."""
    lines = [f"### {row['condition']} ({row['description']})", "",
             "| model | N5 position (m) | N5 vs NN (m) | N30 position (m) | N30 vs NN (m) | "
             "N30 orientation (rad) | N30 vs NN (rad) | N30 edge position (m) | N30 nodes |",
             "|---|---|---|---|---|---|---|---|---|"]
    for label, per_n in row["models"].items():
        n5, n30 = per_n.get("n5", {}), per_n.get("n30", {})
        lines.append(
            f"| {label} | {_num(n5.get('position', {}).get('mean'))} | {_diff(n5, 'position')} "
            f"| {_num(n30.get('position', {}).get('mean'))} | {_diff(n30, 'position')} "
            f"| {_num(n30.get('orientation', {}).get('mean'))} | {_diff(n30, 'orientation')} "
            f"| {_num(n30.get('edge_position'))} | {_num(n30.get('nodes'), 0)} |")
    return lines + [""]


def target_table(moves: dict) -> list[str]:
    targets = moves["targets"]
    first, second = moves["mirrored_pair"]
    lines = ["### Move to target (benchmark world)", "",
             "Targets (x, y, yaw): " + ", ".join(
                 f"{i}: ({x:.3f}, {y:.3f}, {yaw:.3f})" for i, (x, y, yaw) in enumerate(targets))
             + f"; targets {first} and {second} mirror each other around ±π.", "",
             "| model | protocol | reached | mean frames | per target | mirrored pair | gap |",
             "|---|---|---|---|---|---|---|"]
    for label, per_variant in moves["models"].items():
        for variant, s in per_variant.items():
            per_target = " / ".join(_num(t["frames"], 0) for t in s["per_target"])
            pair = " / ".join(_num(f, 0) for f in s["mirrored_frames"])
            gap = s["mirrored_gap"]
            lines.append(f"| {label} | {variant} | {s['reached']}/{s['runs']} | "
                         f"{_num(s['frames'], 1)} | {per_target} | {pair} | "
                         f"{'–' if gap is None else f'{100 * gap:.0f} %'} |")
    return lines + [""]


def goal_lines(goals: dict) -> list[str]:
    lines = ["### Goals of the default presets", "",
             "N30 paired differences ≤ 0, N5 ≤ 0.6 x the baseline's, nodes ≤ 2 % of the "
             f"baseline's, move to target: all reached, mean ≤ {GOAL_FRAMES} frames, mirrored "
             f"targets within {100 * GOAL_MIRROR_SHARE:.0f} %.", ""]
    for label, per_condition in goals.items():
        missed = [f"{where}.{name} = {_num(g['value'])} (limit {_num(g['limit'])})"
                  for where, entry in per_condition.items() if isinstance(entry, dict)
                  for name, g in entry.items() if not g["met"]]
        lines.append(f"- **{label}**: " + ("all met" if not missed else
                                           f"{len(missed)} missed: " + "; ".join(missed)))
    return lines + [""]


def write_suite_report(out_dir: Path, result: dict, figures: list[str]) -> Path:
    lines = [f"# Generalisation suite, draw {result['draw']}", "",
             f"{result['folds']} folds per condition; final block errors over the 21 test "
             "runs, mean over folds; `vs NN`: mean of the per-fold differences model - "
             "nearest-neighbour baseline on the same frames (folds where the model is not "
             f"worse). Commit {result.get('commit')}, {result.get('wall_time_s')} s.", ""]
    for row in result["conditions"]:
        lines += push_table(row)
    lines += target_table(result["move_to_target"])
    lines += goal_lines(result["goals"])
    lines += [f"![{name}]({name})" for name in figures]
    path = Path(out_dir) / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path


def write_suite_results(out_dir: Path, result: dict) -> Path:
    import json

    path = Path(out_dir) / "results.json"
    path.write_text(json.dumps(_strict_json(result), indent=1, allow_nan=False) + "\n")
    return path


EDGE_FIGURE = "generalisation_edge_contacts.png"


def edge_figure(out_dir: Path, conditions: list[dict]) -> str:
    """Per condition, N = 30 position error at each edge-contact test offset (offset over
    the block's half extent across the push), one marker series per model."""
    plt = _pyplot()
    columns = 4
    rows = math.ceil(len(conditions) / columns)
    fig, axes = plt.subplots(rows, columns, figsize=(4 * columns, 3.2 * rows), squeeze=False)
    for ax, row in zip(axes.flat, conditions, strict=False):
        half = row["half_across"]
        for number, (label, per_n) in enumerate(row["models"].items()):
            edges = [p for p in per_n.get("n30", {}).get("per_offset", []) if p["edge"]]
            style = "ks--" if label == BASELINE.label else f"C{number}o-"
            for side in (-1, 1):
                points = [p for p in edges if p["offset"] * side > 0]
                ax.plot([p["offset"] / half for p in points],
                        [p["position"] for p in points], style, markersize=4,
                        label=label if side > 0 else None)
        ax.set_title(row["condition"])
        ax.set_xlabel("offset / half extent")
        ax.set_ylabel("N30 position error (m)")
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(conditions):]:
        ax.axis("off")
    axes[0][0].legend(fontsize=6)
    fig.suptitle("Edge contacts: actuator path within one radius of the block's edge")
    return _save(fig, out_dir, EDGE_FIGURE)

"""The object-object experiment's figures: the ``"object_object"`` list of ``results.json``,
its report section and its end-configuration figure.

Thesis §3.3.3 and §6.1.4 leave "an object pushes another object" open: both models predict
only what the actuator does to an object. The experiment (``protocol.object_object_plan``)
pushes the blue block into the red block behind it and scores each block separately; the
second block's test runs are split into those where reality moved it (more than
``protocol.SECOND_MOVED_POSITION`` m or ``SECOND_MOVED_ORIENTATION`` rad) and those where it
stayed, so that a model that never moves it (the ``thesis`` presets) and one that pushes it
where nothing happened (phantom pushes) both show.
"""

from __future__ import annotations

from pathlib import Path

from . import protocol
from .metrics import mean_std, pose_errors

EXPERIMENT = "object_object"
FIRST, SECOND = protocol.BLUE_BLOCK, protocol.SECOND_BLOCK
# The goals for the default presets: (N, result key) -> bound. "first_position_m"
# is bounded relative to the single-block benchmark below.
GOALS = {(30, "second_moved_position_m"): 0.03, (30, "second_moved_orientation_rad"): 0.10,
         (30, "second_static_position_m"): 0.005}
FIRST_BLOCK_MARGIN = 0.2  # the first block within 20 % of its single-block error
BASELINE_FACTOR = 0.6  # after 5 runs: second-block error <= 0.6 x the baseline's
# Single-block benchmark (README "Push Task Simulation", learning_curve, 20 folds): position
# error after 30 runs, all 21 test positions; the default presets with their frame mirror
# and insertion ceilings (gating and interaction at commit 217e8b5), the others at 4320c65.
SINGLE_BLOCK_POSITION = {"gating/default": 0.0106, "gating/thesis": 0.0303,
                         "interaction/default": 0.0124, "interaction/thesis": 0.0757,
                         "nearest_neighbour": 0.0117}
# The thesis's statement of the problem (§6.1.4, also §3.3.3).
THESIS_STATEMENT = ("Neither model can predict an object that is pushed by another object: "
                    "the gating model decides per object from its relation to the actuator "
                    "alone, the interaction model takes an object's change from its pair "
                    "with the actuator (§3.3.3, §6.1.4).")


def second_block_moved(outcome) -> bool:
    """Did reality move the second block in this test run (start -> actual end)?"""
    position, orientation = pose_errors(outcome.actual_end, outcome.start, SECOND)
    return (position > protocol.SECOND_MOVED_POSITION
            or orientation > protocol.SECOND_MOVED_ORIENTATION)


def _errors(outcomes, name: str, index: int) -> dict:
    return mean_std(o.errors.per_object[name][index] for o in outcomes)


def entry(row: dict, outcomes: list) -> dict:
    """One ``results.json`` entry of the ``"object_object"`` list (issue 17, Deliver 5):
    means over every test run of every fold (each fold holds the same test grid)."""
    moved = [o for o in outcomes if second_block_moved(o)]
    static = [o for o in outcomes if not second_block_moved(o)]
    counts = row.get("node_counts") or {}
    return {
        "model": row["model"], "train_runs": row["n"], "folds": row["folds"],
        "second_moved_position_m": _errors(moved, SECOND, 0)["mean"],
        "second_moved_orientation_rad": _errors(moved, SECOND, 1)["mean"],
        "second_static_position_m": _errors(static, SECOND, 0)["mean"],
        "second_position_m": _errors(outcomes, SECOND, 0)["mean"],
        "first_position_m": _errors(outcomes, FIRST, 0)["mean"],
        "first_orientation_rad": _errors(outcomes, FIRST, 1)["mean"],
        "nodes": sum(stat["mean"] for stat in counts.values()) if counts else None,
        "test_runs": {"second_moved": len(moved), "second_static": len(static)},
    }


def entries(rows: list[dict], push_outcomes: dict) -> list[dict]:
    """The ``"object_object"`` list from the push rows and their outcomes."""
    found = []
    for row in rows:
        if row["experiment"] != EXPERIMENT:
            continue
        key = (row["experiment"], row["variant"], row["model"], row["n"])
        found.append(entry(row, push_outcomes[key]))
    return found


def goal_texts(item: dict, by_key: dict) -> list[str]:
    """The issue's goals that apply to one entry (default presets), met or missed."""
    model, n = item["model"], item["train_runs"]
    if not model.endswith("/default"):
        return []
    texts = []
    for (goal_n, key), bound in GOALS.items():
        if n == goal_n and item[key] is not None:
            texts.append(_verdict(key, item[key], bound))
    reference = SINGLE_BLOCK_POSITION.get(model)
    if n == 30 and reference is not None and item["first_position_m"] is not None:
        texts.append(_verdict("first_position_m", item["first_position_m"],
                              (1 + FIRST_BLOCK_MARGIN) * reference))
    baseline = by_key.get(("nearest_neighbour", n))
    if n == 5 and baseline is not None and baseline["second_position_m"] is not None:
        texts.append(_verdict("second_position_m", item["second_position_m"],
                              BASELINE_FACTOR * baseline["second_position_m"]))
    return texts


def _verdict(key: str, value: float, bound: float) -> str:
    if value <= bound:
        return f"{key} met (≤ {bound:.4f})"
    return f"**{key} missed** ({value:.4f} > {bound:.4f})"


def _cell(value, digits: int = 4) -> str:
    return "–" if value is None else f"{value:.{digits}f}"


def report_section(items: list[dict]) -> list[str]:
    """The report's object-object table: each block separately, the goals beside them."""
    by_key = {(i["model"], i["train_runs"]): i for i in items}
    lines = ["## Object-object interactions (the open problem of §3.3.3, §6.1.4)", "",
             f"Thesis: {THESIS_STATEMENT}", "",
             "Second block split into the test runs where reality moved it "
             f"(> {protocol.SECOND_MOVED_POSITION} m or > "
             f"{protocol.SECOND_MOVED_ORIENTATION} rad) and where it stayed.", "",
             "| model | N | folds | second, moved: position (m) | orientation (rad) | "
             "second, static: position (m) | second, all (m) | first: position (m) | "
             "orientation (rad) | nodes | goals |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for item in items:
        goals = "; ".join(goal_texts(item, by_key))
        lines.append(
            f"| {item['model']} | {'' if item['train_runs'] is None else item['train_runs']} "
            f"| {item['folds']} | {_cell(item['second_moved_position_m'])} | "
            f"{_cell(item['second_moved_orientation_rad'])} | "
            f"{_cell(item['second_static_position_m'])} | {_cell(item['second_position_m'])} | "
            f"{_cell(item['first_position_m'])} | {_cell(item['first_orientation_rad'])} | "
            f"{_cell(item['nodes'], 1)} | {goals} |")
    if items:
        runs = items[0]["test_runs"]
        lines += ["", f"Test runs of one model and N, all folds pooled: {runs['second_moved']} "
                  f"with the second block moved, {runs['second_static']} with it static."]
    return lines + [""]


def end_configuration_figure(out_dir: Path, label: str, outcomes) -> str:
    """Both blocks at the end of the test runs of the first fold, one row per placement of
    the second block, every second test offset (actual opaque, predicted translucent, as
    Fig. 5.7/5.11 draw them)."""
    from .report import _pyplot, _save, _slug, draw_end_configuration

    plt = _pyplot()
    first_fold = min(o.fold for o in outcomes)
    placements = {}
    for outcome in outcomes:
        if outcome.fold == first_fold and outcome.actual_end is not None:
            red = outcome.start.get(SECOND)
            placements.setdefault((round(red.x, 3), round(red.y, 3)), []).append(outcome)
    rows = [sorted(items, key=lambda o: o.offset)[::2] for _, items in sorted(placements.items())]
    columns = max(len(r) for r in rows)
    fig, axes = plt.subplots(len(rows), columns, figsize=(1.5 * columns, 2.4 * len(rows)),
                             squeeze=False)
    colors = {protocol.ACTUATOR: "black", FIRST: "tab:blue", SECOND: "tab:red"}
    for ax_row, (placement, shown) in zip(axes, zip(sorted(placements), rows, strict=True),
                                          strict=True):
        for ax in ax_row:
            ax.axis("off")
        for ax, outcome in zip(ax_row, shown, strict=False):
            ax.axis("on")
            draw_end_configuration(
                ax, outcome, colors,
                f"{outcome.offset:+.3f}, red {placement[0]:+.2f}/{placement[1]:.2f}", 6,
                (-0.9, 0.9), (-0.1, 1.5))
    fig.suptitle(f"End configurations, object_object: {label} (opaque actual, translucent "
                 "predicted)", fontsize=9)
    return _save(fig, out_dir, f"end_configurations_object_object_{_slug(label)}.png")

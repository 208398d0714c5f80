"""``results.json``, ``report.md`` and the figures of an evaluation.

Every table puts the thesis's published numbers (§5.2.4, §5.3.3, Tables 5.6/5.7), the
thesis's reference implementation measured on pushlearn's PyBullet world, and pushlearn's
goals for the ``default`` preset beside the measured values; a missed goal is reported with
the amount by which it is missed. Figures follow Fig. 5.3-5.7, 5.9-5.11 and 5.15.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from . import object_object, protocol

# §5.2.4 (Fig. 5.3/5.4): (position mean, std, orientation mean, std) over all 21 positions.
THESIS_CURVE = {
    ("gating", 1): (0.22, 0.15, 0.89, 0.68), ("gating", 10): (0.05, 0.04, 0.18, 0.12),
    ("gating", 30): (0.04, 0.03, 0.10, 0.08),
    ("interaction", 1): (0.24, 0.15, 0.8, 0.5), ("interaction", 10): (0.12, 0.08, 0.33, 0.16),
    ("interaction", 30): (0.09, 0.05, 0.25, 0.09),
}
# The thesis's reference implementation on pushlearn's PyBullet world: (position, orientation).
REFERENCE_CURVE = {("gating", 5): (0.100, 0.24), ("gating", 30): (0.029, 0.074),
                   ("interaction", 5): (0.18, 0.39), ("interaction", 30): (0.075, 0.27)}
# Goals of the default preset: (max position error, max orientation error or None).
GOALS_CURVE = {("gating", 5): (0.05, None), ("gating", 30): (0.015, 0.035),
               ("interaction", 30): (0.035, 0.12)}
# Tables 5.6/5.7: per target (reached of 5, mean frames over all runs, over reached runs).
THESIS_TARGETS = {
    "gating": ((4, 2271.0, 2088.8), (5, 1695.0, 1695.0), (5, 1147.4, 1147.4),
               (5, 1597.4, 1597.4)),
    "interaction": ((3, 2689.2, 2482.0), (4, 2430.4, 2288.0), (5, 1377.6, 1377.6),
                    (2, 2492.2, 1730.5)),
}
# Reference implementation on pushlearn's world: (reached, runs, mean frames or None).
REFERENCE_TARGETS = {("gating", ""): (20, 20, 1120), ("interaction", ""): (20, 20, 1530),
                     ("gating", "jitter"): (40, 40, None),
                     ("interaction", "jitter"): (33, 40, None)}
GOAL_TARGET_FRAMES = 800

EXPERIMENT_TITLES = {
    "learning_curve": "Push task, random training runs (§5.2.4, Fig. 5.3/5.4)",
    "fixed_training": "Push task, fixed training at -0.18, 0, 0.18 (§5.2.4, Fig. 5.5/5.6)",
    "online": "Push task with constant feedback (§5.2.4, online variant)",
    "two_objects": "Push task with two objects (§5.2.5, Fig. 5.9-5.11)",
    "object_object": "Object-object interactions (§3.3.3, §6.1.4)",
    "move_to_target": "Move to target (§5.3, Tables 5.6/5.7)",
}


def _fmt(stat: dict, digits: int = 3) -> str:
    if not stat or stat.get("n", 0) == 0 or not math.isfinite(stat["mean"]):
        return "–"
    return f"{stat['mean']:.{digits}f} ± {stat['std']:.{digits}f}"


def _goal_text(value: float, goal: float, unit: str) -> str:
    if value <= goal:
        return f"met (≤ {goal:g} {unit})"
    digits = 1 if unit == "frames" else 3
    return f"**missed by {value - goal:.{digits}f} {unit}** ({value:.{digits}f} > {goal:g})"


def _variant_title(experiment: str, variant: str) -> str:
    title = EXPERIMENT_TITLES.get(experiment, experiment)
    return f"{title} — variant `{variant}`" if variant else title


def _strict_json(value):
    """NaN/inf (e.g. the mean of no runs) -> null, so that every JSON reader accepts it."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _strict_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_strict_json(v) for v in value]
    return value


def write_results(out_dir: Path, rows: list[dict], meta: dict) -> Path:
    path = Path(out_dir) / "results.json"
    path.write_text(json.dumps(_strict_json({**meta, "results": rows}), indent=1,
                               allow_nan=False) + "\n")
    return path


def where_errors_come_from(metrics: dict) -> str:
    """Which test positions carry the position error: the share of the error sum at the
    positions that do not touch the block (predicted pushes that never happen) and the
    three worst positions."""
    per = metrics["per_position"]
    total = sum(p["position"]["mean"] for p in per) or 1.0
    missing = sum(p["position"]["mean"] for p in per if not p["interacting"])
    worst = sorted(per, key=lambda p: -p["position"]["mean"])[:3]
    listed = ", ".join(f"{p['offset']:+.3f} m ({p['position']['mean']:.3f} m / "
                       f"{p['orientation']['mean']:.3f} rad"
                       f"{'' if p['interacting'] else ', no contact'})" for p in worst)
    return (f"{100.0 * missing / total:.0f} % of the position error sum at positions without "
            f"contact; worst start offsets {listed}")


def _paired_text(row: dict) -> str:
    """Mean per-fold difference to the nearest-neighbour baseline on the same frames, and in
    how many folds the model is not worse (position)."""
    paired = row.get("vs_baseline")
    if not paired or not paired["position"]["per_fold"]:
        return ""
    position, orientation = paired["position"], paired["orientation"]
    return (f"{position['mean']:+.4f} / {orientation['mean']:+.4f} "
            f"({position['folds_not_worse']}/{len(position['per_fold'])} folds not worse)")


def _push_section(rows: list[dict]) -> list[str]:
    experiment, variant = rows[0]["experiment"], rows[0]["variant"]
    misses = []
    lines = [f"## {_variant_title(experiment, variant)}", "",
             "| model | N | folds | position all (m) | orientation all (rad) | "
             "position interacting (m) | orientation interacting (rad) | actuator (m) | "
             "vs baseline, paired (m / rad) | thesis (m / rad) | reference impl. (m / rad) | "
             "goal |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in rows:
        m = row["metrics"]
        kind, n = row["kind"], row["n"]
        thesis = reference = goal = ""
        if experiment == "learning_curve":
            if (kind, n) in THESIS_CURVE:
                t = THESIS_CURVE[(kind, n)]
                thesis = f"{t[0]} ± {t[1]} / {t[2]} ± {t[3]}"
            if (kind, n) in REFERENCE_CURVE:
                ref_pos, ref_ori = REFERENCE_CURVE[(kind, n)]
                reference = (f"{ref_pos} / {ref_ori} (ours "
                             f"{m['all']['position']['mean'] - ref_pos:+.3f} / "
                             f"{m['all']['orientation']['mean'] - ref_ori:+.3f})")
            if row["preset"] == "default" and (kind, n) in GOALS_CURVE:
                pos_goal, ori_goal = GOALS_CURVE[(kind, n)]
                parts = [_goal_text(m["all"]["position"]["mean"], pos_goal, "m")]
                if ori_goal is not None:
                    parts.append(_goal_text(m["all"]["orientation"]["mean"], ori_goal, "rad"))
                goal = "; ".join(parts)
                if "missed" in goal:
                    misses.append(f"- {row['model']}, N = {n}: {where_errors_come_from(m)}")
        lines.append(
            f"| {row['model']} | {'' if n is None else n} | {row['folds']} | "
            f"{_fmt(m['all']['position'])} | {_fmt(m['all']['orientation'])} | "
            f"{_fmt(m['interacting']['position'])} | {_fmt(m['interacting']['orientation'])} | "
            f"{_fmt(m['all']['actuator'], 4)} | {_paired_text(row)} | {thesis} | {reference} "
            f"| {goal} |")
    if misses:
        lines += ["", "Where the errors of missed goals come from:", ""] + misses
    several = [r for r in rows if len(r["metrics"].get("objects", {})) > 1]
    if several:
        lines += ["", "Per object (all test positions; the row above takes the worse object "
                  "of each run):", "", "| model | object | position (m) | orientation (rad) |",
                  "|---|---|---|---|"]
        for row in several:
            for name, stats in row["metrics"]["objects"].items():
                lines.append(f"| {row['model']} | {name} | {_fmt(stats['position'])} | "
                             f"{_fmt(stats['orientation'])} |")
    counted = [r for r in rows if r["node_counts"]]
    if counted:
        lines += ["", "Nodes per learner after training (mean ± std over folds; "
                  "cf. Tables 5.4/5.5):", "", "| model | N | nodes |", "|---|---|---|"]
        for row in counted:
            nodes = ", ".join(f"{name}: {s['mean']:.1f} ± {s['std']:.1f}"
                              for name, s in row["node_counts"].items())
            lines.append(f"| {row['model']} | {'' if row['n'] is None else row['n']} "
                         f"| {nodes} |")
    return lines + [""]


def _target_section(rows: list[dict]) -> list[str]:
    variant = rows[0]["variant"]
    lines = [f"## {_variant_title('move_to_target', variant)}", "",
             "| model | target | reached | residual position (m) | residual orientation (rad)"
             " | frames all (reached) | thesis reached / frames |", "|---|---|---|---|---|---|---|"]
    for row in rows:
        kind = row["kind"]
        for t in row["metrics"]["targets"]:
            thesis = ""
            if kind in THESIS_TARGETS and variant == "":
                r, f_all, f_reached = THESIS_TARGETS[kind][t["target"] - 1]
                thesis = f"{r}/5, {f_all} ({f_reached})"
            lines.append(
                f"| {row['model']} | {t['target']} | {t['reached']}/{t['runs']} | "
                f"{_fmt(t['residual_position'])} | {_fmt(t['residual_orientation'])} | "
                f"{_fmt(t['frames_all'], 1)} ({_fmt(t['frames_reached'], 1)}) | {thesis} |")
    lines += ["", "| model | reached | mean frames (reached runs) | thesis | reference impl. | "
              "goal |", "|---|---|---|---|---|---|"]
    for row in rows:
        m = row["metrics"]
        ref = REFERENCE_TARGETS.get((row["kind"], variant))
        ref_text = "" if ref is None else f"{ref[0]}/{ref[1]}" + (
            f", ≈{ref[2]} frames" if ref[2] else "")
        goal = ""
        if row["preset"] == "default":
            parts = []
            missing = m["runs"] - m["reached"]
            parts.append("all reached" if missing == 0 else f"**{missing} runs short**")
            frames = m["frames_reached"]["mean"]
            if m["reached"]:
                parts.append(_goal_text(frames, GOAL_TARGET_FRAMES, "frames"))
            goal = "; ".join(parts)
        thesis = THESIS_TARGETS.get(row["kind"]) if variant == "" else None
        thesis_text = "" if thesis is None else (
            f"{sum(t[0] for t in thesis)}/20, "
            f"{sum(t[1] for t in thesis) / len(thesis):.0f} frames on average")
        lines.append(f"| {row['model']} | {m['reached']}/{m['runs']} | "
                     f"{_fmt(m['frames_reached'], 1)} | {thesis_text} | {ref_text} | {goal} |")
    return lines + [""]


def write_report(out_dir: Path, rows: list[dict], meta: dict, figures: list[str]) -> Path:
    lines = ["# pushlearn evaluation", "",
             f"Sources: {', '.join(meta.get('sources', [])) or 'in-process simulation'}. "
             f"Models: {', '.join(meta.get('models', []))}. Errors are mean ± std pooled over "
             "all test runs of all folds (§5.2.2); *interacting* = the test positions where "
             "the actuator moved a block (the thesis's 15 of 21).", ""]
    sections = {}
    order = {name: i for i, name in enumerate(protocol.EXPERIMENTS)}
    for row in sorted(rows, key=lambda r: (order.get(r["experiment"], len(order)),
                                           r["variant"])):
        sections.setdefault((row["experiment"], row["variant"]), []).append(row)
    for (experiment, _variant), items in sections.items():
        if experiment == "move_to_target":
            lines += _target_section(items)
        elif experiment == object_object.EXPERIMENT:
            lines += object_object.report_section(meta.get(object_object.EXPERIMENT, []))
        else:
            lines += _push_section(items)
    if figures:
        lines += ["## Figures", ""] + [f"![{name}]({name})" for name in figures] + [""]
    path = Path(out_dir) / "report.md"
    path.write_text("\n".join(lines))
    return path


# ---------------------------------------------------------------------- figures
def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _slug(text: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in text).strip("_")


def _label_axes(axes, titles, xlabel: str) -> None:
    """Title, x label and grid of each subplot."""
    for ax, title in zip(axes, titles, strict=True):
        ax.set_title(title)
        ax.set_xlabel(xlabel)
        ax.grid(alpha=0.3)


def _save(fig, out_dir: Path, name: str) -> str:
    """Write ``fig`` to out_dir/name (90 dpi) and close it; returns ``name``."""
    fig.tight_layout()
    fig.savefig(Path(out_dir) / name, dpi=90)
    _pyplot().close(fig)
    return name


def learning_curve_figure(out_dir: Path, rows: list[dict]) -> list[str]:
    """Fig. 5.3/5.4: errors against the number of training runs, error bars = 1 std;
    solid = all 21 positions, dashed = interacting positions."""
    plt = _pyplot()
    curve = [r for r in rows if r["experiment"] == "learning_curve" and r["n"] is not None]
    names = []
    for kind in sorted({r["kind"] for r in curve} - {"nearest_neighbour"}):
        fig, axes = plt.subplots(1, 3, figsize=(15, 4))
        labels = sorted({r["model"] for r in curve if r["kind"] in (kind, "nearest_neighbour")})
        all_ns = sorted({r["n"] for r in curve})
        for number, label in enumerate(labels):
            items = sorted((r for r in curve if r["model"] == label), key=lambda r: r["n"])
            # N on an ordinal axis as in Fig. 5.3/5.4; models side by side, not on top
            xs = [all_ns.index(r["n"]) + 0.08 * (number - (len(labels) - 1) / 2)
                  for r in items]
            color = f"C{number}"
            for ax, quantity in zip(axes, ("position", "orientation", "actuator"), strict=True):
                for group, style in (("all", "-"), ("interacting", "--")):
                    means = [r["metrics"][group][quantity]["mean"] for r in items]
                    stds = [r["metrics"][group][quantity]["std"] for r in items]
                    ax.errorbar(xs, means, yerr=stds, linestyle=style, marker="o", capsize=3,
                                color=color, label=f"{label} ({group})")
        for ax in axes:
            ax.set_xticks(range(len(all_ns)), [str(n) for n in all_ns])
        _label_axes(axes, ("block position error (m)", "block orientation error (rad)",
                           "actuator position error (m)"), "training runs N")
        axes[0].legend(fontsize=7)
        fig.suptitle(f"Learning curve, {kind} model (cf. Fig. 5.3/5.4)")
        names.append(_save(fig, out_dir, f"learning_curve_{kind}.png"))
    return names


def per_position_figure(out_dir: Path, row: dict, train_offsets) -> str:
    """Fig. 5.5/5.6/5.9/5.10: errors at each test position, training positions as lines."""
    plt = _pyplot()
    per = row["metrics"]["per_position"]
    offsets = [p["offset"] for p in per]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4))
    width = 0.8 * (offsets[1] - offsets[0]) if len(offsets) > 1 else 0.03
    for ax, quantity, unit in ((axes[0], "position", "m"), (axes[1], "orientation", "rad")):
        ax.bar(offsets, [p[quantity]["mean"] for p in per], width=width,
               yerr=[p[quantity]["std"] for p in per], capsize=2, color="tab:blue")
        for offset in train_offsets:
            ax.axvline(offset, color="black", linewidth=1.5)
        ax.set_xlabel("actuator start x (m)")
        ax.set_ylabel(f"{quantity} error ({unit})")
        ax.grid(alpha=0.3)
    n_text = "" if row["n"] is None else f", N = {row['n']}"
    fig.suptitle(f"{row['experiment']} {row['variant']}: {row['model']}{n_text}")
    name = f"per_position_{_slug(row['experiment'] + '_' + row['variant'])}_" \
           f"{_slug(row['model'])}{'' if row['n'] is None else '_n' + str(row['n'])}.png"
    return _save(fig, out_dir, name)


def _draw_object(ax, obj, alpha: float, color):
    from matplotlib.patches import Circle, Polygon

    from pushlearn_models.core.features import outline

    corners, radius = outline(obj)
    if radius > 0:
        ax.add_patch(Circle(corners[0], radius, color=color, alpha=alpha))
    else:
        ax.add_patch(Polygon(corners, closed=True, color=color, alpha=alpha))


def draw_end_configuration(ax, outcome, colors: dict, title: str, title_size: float,
                           xlim: tuple[float, float], ylim: tuple[float, float]) -> None:
    """One panel of an end-configuration figure: the actual end state opaque, the predicted
    one translucent, objects coloured by name (gray for others), equal axes, no ticks."""
    for world, alpha in ((outcome.actual_end, 1.0), (outcome.predicted_end, 0.35)):
        for obj in world.objects:
            _draw_object(ax, obj, alpha, colors.get(obj.name, "tab:gray"))
    ax.set_title(title, fontsize=title_size)
    ax.set_aspect("equal")
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_xticks([])
    ax.set_yticks([])


def end_configuration_figure(out_dir: Path, label: str, experiment: str, outcomes) -> str:
    """Fig. 5.7/5.11: actual end states opaque, predicted ones translucent, every 2nd test
    position of the first fold."""
    plt = _pyplot()
    first_fold = min(o.fold for o in outcomes)
    shown = sorted((o for o in outcomes if o.fold == first_fold and o.actual_end is not None),
                   key=lambda o: o.offset)[::2]
    fig, axes = plt.subplots(1, len(shown), figsize=(1.6 * len(shown), 2.4), squeeze=False)
    colors = {protocol.ACTUATOR: "black", protocol.BLUE_BLOCK: "tab:blue",
              protocol.RED_BLOCK: "tab:red"}
    for ax, outcome in zip(axes[0], shown, strict=True):
        xs = [o.x for o in outcome.actual_end.objects]
        draw_end_configuration(ax, outcome, colors, f"{outcome.offset:+.3f}", 8,
                               (min(xs) - 0.4, max(xs) + 0.4), (-0.1, 1.1))
    fig.suptitle(f"End configurations, {experiment}: {label} (opaque actual, translucent "
                 "predicted)", fontsize=9)
    return _save(fig, out_dir, f"end_configurations_{_slug(experiment)}_{_slug(label)}.png")


def target_trace_figure(out_dir: Path, label: str, variant: str, outcomes,
                        target_index: int = 0) -> str | None:
    """Fig. 5.15: position, orientation and combined error over the frames of the runs
    towards one target."""
    runs = [o for o in outcomes if o.target_index == target_index and o.trace]
    if not runs:
        return None
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(15, 3.6))
    for outcome in runs:
        pos = [p for p, _ in outcome.trace]
        ori = [o for _, o in outcome.trace]
        tag = f"rep {outcome.repetition} ({'reached' if outcome.reached else 'missed'})"
        axes[0].plot(pos, label=tag)
        axes[1].plot(ori)
        axes[2].plot([math.hypot(p, o) for p, o in outcome.trace])
    _label_axes(axes, ("position error (m)", "orientation error (rad)", "combined error"),
                "frame")
    axes[2].axhline(protocol.TARGET_TOLERANCE, color="black", linestyle=":")
    axes[0].legend(fontsize=7)
    fig.suptitle(f"Move to target {target_index + 1}: {label} {variant} (cf. Fig. 5.15)")
    name = f"target_traces_{_slug(label)}{'_' + variant if variant else ''}.png"
    return _save(fig, out_dir, name)


def training_offsets(experiment: str, variant: str) -> tuple[float, ...]:
    if experiment == "fixed_training":
        return protocol.FIXED_TRAIN_OFFSETS
    if experiment == "two_objects":
        extra = (protocol.TWO_OBJECT_SEPARATING_OFFSET,) if variant == "separating" else ()
        return protocol.TWO_OBJECT_TRAIN_OFFSETS + extra
    return ()


def _largest_n_rows(rows: list[dict], experiment: str) -> list[dict]:
    """The rows of ``experiment`` at each model's largest N (and its recorded rows)."""
    largest = {}
    for row in rows:
        if row["experiment"] == experiment and row["n"] is not None:
            largest[row["model"]] = max(largest.get(row["model"], 0), row["n"])
    return [row for row in rows if row["experiment"] == experiment
            and row["n"] == largest.get(row["model"])]


def _draw_figure(task) -> list[str]:
    """One figure job of ``write_figures``: (figure function, arguments) -> file names."""
    function, args = task
    drawn = function(*args)
    if isinstance(drawn, list):
        return drawn
    return [drawn] if drawn else []


def write_figures(out_dir: Path, push_rows: list[dict], push_outcomes: dict,
                  target_outcomes: dict, workers: int = 1) -> list[str]:
    """Every figure of the report, drawn on ``workers`` processes; their file names in the
    report's order."""
    from .offline import run_tasks

    jobs = [(learning_curve_figure, (out_dir, push_rows))]
    curve_ends = {id(row) for row in _largest_n_rows(push_rows, "learning_curve")}
    for row in push_rows:
        detailed = row["experiment"] in ("fixed_training", "two_objects", "online") or (
            id(row) in curve_ends)
        if detailed:
            jobs.append((per_position_figure, (
                out_dir, row, training_offsets(row["experiment"], row["variant"]))))
            key = (row["experiment"], row["variant"], row["model"], row["n"])
            if row["experiment"] != "online":
                jobs.append((end_configuration_figure, (
                    out_dir, row["model"],
                    f"{row['experiment']} {row['variant']}"
                    f"{'' if row['n'] is None else ' N=' + str(row['n'])}".replace("  ", " "),
                    push_outcomes[key])))
    jobs += [(object_object.end_configuration_figure,
              (out_dir, f"{row['model']}{'' if row['n'] is None else ' N=' + str(row['n'])}",
               push_outcomes[(row["experiment"], row["variant"], row["model"], row["n"])]))
             for row in _largest_n_rows(push_rows, object_object.EXPERIMENT)]
    for (variant, label), outcomes in target_outcomes.items():
        jobs.append((target_trace_figure, (out_dir, label, variant, outcomes)))
    return [name for names in run_tasks(_draw_figure, jobs, "figures", workers)
            for name in names]

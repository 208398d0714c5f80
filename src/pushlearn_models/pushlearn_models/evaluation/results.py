"""Scored outcomes -> the rows of ``results.json`` (experiment, model, preset, N, folds,
metrics), aggregated over folds as the thesis reports them (§5.2.2: 20 repetitions, mean and
standard deviation; Tables 5.4-5.7)."""

from __future__ import annotations

from collections import defaultdict

from .metrics import fold_means, mean_std, paired_difference, summarize_push, summarize_targets
from .offline import BASELINE_KIND


def _node_count_stats(counts: list[dict]) -> dict:
    names = sorted({name for c in counts for name in c})
    return {name: mean_std(c.get(name, 0) for c in counts) for name in names}


def push_rows(push_results, recorded=None) -> tuple[list[dict], dict]:
    """Rows per (experiment, variant, model, N) from ``evaluate_push_groups`` results, plus
    the outcomes behind each row (key -> list of PushOutcome) for the figures.
    ``recorded``: (experiment, variant, ModelSpec, [PushOutcome]) re-scored from bags."""
    outcomes, counts, folds, models = (defaultdict(list), defaultdict(list),
                                       defaultdict(set), {})
    for key, model_spec, points in push_results:
        experiment, variant, fold, _ = key
        for point in points:
            row_key = (experiment, variant, model_spec.label, point["n"])
            outcomes[row_key].extend(point["outcomes"])
            counts[row_key].append(point["node_counts"])
            folds[row_key].add(fold)
            models[row_key] = model_spec
    for experiment, variant, model_spec, items in recorded or ():
        if items:
            row_key = (experiment, variant, model_spec.label, None)
            outcomes[row_key].extend(items)
            folds[row_key].update(o.fold for o in items)
            models[row_key] = model_spec
    rows = []
    for row_key in sorted(outcomes, key=lambda k: (k[0], k[1], k[2], k[3] or 0)):
        experiment, variant, label, n = row_key
        spec = models[row_key]
        rows.append({"experiment": experiment, "variant": variant, "model": label,
                     "kind": spec.kind, "preset": spec.preset, "n": n,
                     "folds": len(folds[row_key]),
                     "metrics": summarize_push(outcomes[row_key]),
                     "node_counts": _node_count_stats(counts.get(row_key, [])),
                     "per_fold": {q: fold_means(outcomes[row_key], q)
                                  for q in ("position", "orientation")}})
    _add_paired_baseline(rows)
    return rows, dict(outcomes)


def _add_paired_baseline(rows: list[dict]) -> None:
    """Each learner's row gets ``vs_baseline``: per-fold differences to the baseline row of
    the same experiment, variant and N (the same frames), when there is one."""
    baselines = {(r["experiment"], r["variant"], r["n"]): r for r in rows
                 if r["kind"] == BASELINE_KIND}
    for row in rows:
        base = baselines.get((row["experiment"], row["variant"], row["n"]))
        if base is not None and row is not base and row["n"] is not None:
            row["vs_baseline"] = {q: paired_difference(row["per_fold"][q], base["per_fold"][q])
                                  for q in ("position", "orientation")}


def target_rows(target_results, max_frames: int) -> tuple[list[dict], dict]:
    """Rows per (variant, model) from (variant, model spec, TargetOutcome) triples, plus the
    outcomes (with their error traces) per row key."""
    grouped, models = defaultdict(list), {}
    for variant, model_spec, outcome in target_results:
        grouped[(variant, model_spec.label)].append(outcome)
        models[(variant, model_spec.label)] = model_spec
    rows = []
    for key in sorted(grouped):
        variant, label = key
        spec = models[key]
        items = grouped[key]
        rows.append({
            "experiment": "move_to_target", "variant": variant, "model": label,
            "kind": spec.kind, "preset": spec.preset, "n": None,
            "folds": len({o.repetition for o in items}),
            "metrics": summarize_targets(items, max_frames),
            "runs": [{"target": o.target_index + 1, "repetition": o.repetition,
                      "reached": o.reached, "frames": o.frames,
                      "position_error": o.position_error,
                      "orientation_error": o.orientation_error} for o in items],
        })
    return rows, dict(grouped)

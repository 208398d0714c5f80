#!/usr/bin/env python3
"""Cost of one AITM update (``learn_one``) and one query (``predict_one``) against node count.

Networks of 100, 1,000, 10,000 and 30,000 nodes are built directly (nodes on a 3-D manifold in an
8-D input space, like the gating model's relative features; 3-D outputs). Each repetition
starts from a fresh copy of the network and times single calls with samples near the
nodes; the script prints the median and p99 of all calls (µs) for the ``thesis`` and
``default`` presets (cell index from 8,192 nodes), and for brute-force search alone (index
off) so that the index's effect on growth is visible. The machine is shared and noisy:
compare rows of one run, not runs.

    source scripts/env.sh && python scripts/bench/bench_aitm.py [--out FILE.json]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import platform
import statistics
import time

import numpy as np
from pushlearn_models.core.aitm import AITM
from pushlearn_models.core.config import preset

INPUT_DIM, OUTPUT_DIM, LATENT_DIM = 8, 3, 3
SIZES = (100, 1_000, 10_000, 30_000)


def _manifold(rng: np.random.Generator, count: int, embedding: np.ndarray):
    latent = rng.uniform(-1.0, 1.0, size=(count, LATENT_DIM))
    return latent @ embedding, np.sin(3.0 * latent) * 0.01


def _network(config, size: int, embedding: np.ndarray) -> dict:
    """The state dict of a network with ``size`` nodes chained by edges."""
    rng = np.random.default_rng(size)
    w_in, w_out = _manifold(rng, size, embedding)
    net = AITM(INPUT_DIM, OUTPUT_DIM, config=config)
    state = net.state_dict()
    state.update(alive=np.ones(size, dtype=bool), free_rows=np.zeros(0, dtype=np.int64),
                 w_in=w_in, squared_norms=np.einsum("ij,ij->i", w_in, w_in), w_out=w_out,
                 absorbed=np.ones(size),
                 edges=np.stack([np.arange(size - 1), np.arange(1, size)], axis=1))
    if "linear_maps" in state:
        state["linear_maps"] = np.zeros((size, OUTPUT_DIM, INPUT_DIM))
        state["linear_offsets"] = w_out
    return state


def _time_calls(call, samples) -> list[float]:
    times = []
    for x, y in samples:
        start = time.perf_counter_ns()
        call(x, y)
        times.append((time.perf_counter_ns() - start) / 1000.0)
    return times


def _summary(times: list[float]) -> dict:
    ordered = sorted(times)
    return {"median_us": round(statistics.median(ordered), 2),
            "p99_us": round(ordered[min(len(ordered) - 1, int(0.99 * len(ordered)))], 2),
            "calls": len(ordered)}


def bench(config, size: int, repetitions: int, calls: int, embedding: np.ndarray) -> dict:
    state = _network(config, size, embedding)
    rng = np.random.default_rng(1000 + size)
    learn, predict = [], []
    for _ in range(repetitions):
        net = AITM.from_state_dict(state)
        xs, ys = _manifold(rng, calls, embedding)
        samples = list(zip(xs, ys, strict=True))
        predict += _time_calls(lambda x, _y, net=net: net.predict_one(x), samples)
        learn += _time_calls(net.learn_one, samples)
    return {"nodes": size, "learn": _summary(learn), "predict": _summary(predict)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", help="write the figures to this JSON file")
    parser.add_argument("--repetitions", type=int, default=5)
    parser.add_argument("--calls", type=int, default=400, help="timed calls per repetition")
    args = parser.parse_args()
    embedding = np.random.default_rng(0).normal(size=(LATENT_DIM, INPUT_DIM)) * 0.3
    variants = {
        "thesis": preset("thesis").aitm,
        "default": preset("default").aitm,
        "default, brute force": dataclasses.replace(preset("default").aitm,
                                                    index_min_nodes=10**9),
    }
    results = []
    print(f"{'variant':22s} {'nodes':>6s} {'learn med':>10s} {'learn p99':>10s} "
          f"{'query med':>10s} {'query p99':>10s}   (µs per call)")
    for name, config in variants.items():
        for size in SIZES:
            row = {"variant": name, **bench(config, size, args.repetitions, args.calls,
                                            embedding)}
            results.append(row)
            print(f"{name:22s} {size:6d} {row['learn']['median_us']:10.1f} "
                  f"{row['learn']['p99_us']:10.1f} {row['predict']['median_us']:10.1f} "
                  f"{row['predict']['p99_us']:10.1f}")
    if args.out:
        with open(args.out, "w") as handle:
            json.dump({"benchmark": "aitm", "machine": platform.platform(),
                       "python": platform.python_version(), "input_dim": INPUT_DIM,
                       "output_dim": OUTPUT_DIM, "repetitions": args.repetitions,
                       "calls_per_repetition": args.calls, "results": results}, handle,
                      indent=2)
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()

"""The fault figures of multihost.sh --faults beside their loopback reference of the same run.

    python scripts/bench/bench_multihost_faults.py RUN_DIR...

Each RUN_DIR holds a demo.sh output (``demo/``, loopback) and a multihost.sh --faults output
of the same seed (``multihost/``, with ``faults.tsv``), as test_multihost.py's
test_multihost_with_faults_gives_the_demo_results_and_leaves_nothing leaves them in its
tmp_path. Both bags are read with scripts/lib/multihost_audit.py; one Markdown row per run:
lock-step frames/s over the recording and the longest gap between two world states, loopback
beside across hosts (the gap within runs 1..: without faults, the reference for a fault's
pause); the longest pause around each 2 s cable cut and the time from the
cable's return to the next world state; the frames/s while the bandwidth is limited; and the
messages lost (frames missing by the bag's counters, frames missing and samples lost as the
recorder counted them, answered frames without a prediction), loopback beside across hosts.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "lib"))
from multihost_audit import audit, read_faults  # noqa: E402

COLUMNS = ("run", "frames/s loopback / hosts", "longest gap in runs s loopback / hosts",
           "model cable: pause / back after s", "recorder cable: pause / back after s",
           "256 kbit/s: frames/s", "lost loopback / hosts")


def lost(figures: dict) -> str:
    worlds = figures["world_states"]
    return (f"{worlds['frames_missing']}+{worlds['recorder_frames_missing']}"
            f"+{worlds['recorder_samples_lost']}+{figures['predictions']['missing']}")


def row(run_dir: Path) -> list[str]:
    loopback = audit(run_dir / "demo" / "bag", [])
    hosts = audit(run_dir / "multihost" / "bag",
                  read_faults(run_dir / "multihost" / "faults.tsv"))
    cuts = [f"{hosts['faults'][name]['longest_pause_s']:.2f} / "
            f"{hosts['faults'][name]['resumed_after_end_s']:.2f}"
            for name in ("model_cable", "recorder_cable")]
    return [f"{loopback['lockstep']['frames_per_s']:.0f} / {hosts['lockstep']['frames_per_s']:.0f}",
            f"{loopback['lockstep']['longest_pause_in_runs_s']:.2f} / "
            f"{hosts['lockstep']['longest_pause_in_runs_s']:.2f}",
            *cuts, f"{hosts['faults']['sim_bandwidth']['frames_per_s_during']:.1f}",
            f"{lost(loopback)} / {lost(hosts)}"]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=Path)
    args = parser.parse_args(argv)
    print("| " + " | ".join(COLUMNS) + " |")
    print("|" + "---|" * len(COLUMNS))
    for number, run_dir in enumerate(args.runs, 1):
        try:
            print(f"| {number} | " + " | ".join(row(run_dir)) + " |")
        except (OSError, KeyError, TypeError, ValueError) as error:
            print(f"bench_multihost_faults: {run_dir}: {error}", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

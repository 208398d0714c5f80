"""Evaluating bags while the experiments that record further ones are still running.

``scripts/reproduce.sh`` appends every bag directory to a list file once its recorder has
closed it, and a line ``END`` when all experiments are done. ``follow_bags`` reads each
listed bag as soon as it appears and starts evaluating its push-experiment folds (§5.2.1:
train, then predict the test runs open loop) on the worker processes at once, so the
evaluation overlaps the recording of the next bags. A fold recorded without test runs gets
the test runs of the lowest fold of its experiment variant read so far, as
``offline.share_test_runs`` gives them.

What it returns is only a head start: the caller evaluates the complete set of runs with
``offline.evaluate_push_groups(..., known=...)``, which takes a fold's points from here only
where the fold's final stream (after ``share_test_runs`` over all bags) has the same
signature as the stream evaluated here, and evaluates every other fold itself. The results
are therefore those of evaluating all bags at once.
"""

from __future__ import annotations

import time
from pathlib import Path

from . import protocol
from .offline import (
    _push_task,
    group_runs,
    share_test_runs,
    stream_signature,
    worker_pool,
)
from .progress import Progress

END_OF_LIST = "END"
POLL_PERIOD = 0.2  # s between looks at the list file and the workers


class FollowError(RuntimeError):
    """A listed bag could not be read; the text names it and why."""


class BagList:
    """The bag directories appended to a list file, one per line, until a line ``END``."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self._offset = 0
        self._partial = ""
        self.ended = False

    def new_entries(self) -> list[Path]:
        """Bag directories appended since the last call (complete lines only)."""
        try:
            with open(self.path, encoding="utf-8") as stream:
                stream.seek(self._offset)
                text = stream.read()
                self._offset = stream.tell()
        except FileNotFoundError:
            return []
        lines = (self._partial + text).split("\n")
        self._partial = lines.pop()  # an unfinished last line waits for its newline
        entries = []
        for line in (line.strip() for line in lines):
            if line == END_OF_LIST:
                self.ended = True
            elif line and not self.ended:
                entries.append(Path(line))
        return entries


def _is_push_fold(key) -> bool:
    return key[0] in protocol.PUSH_EXPERIMENTS


class _Evaluation:
    """Reads bags and evaluates their folds on a worker pool as they become known."""

    def __init__(self, pool, read_bag, models, n_list, plan):
        self.pool, self.read_bag = pool, read_bag
        self.models, self.n_list, self.plan = models, tuple(n_list), plan
        self.reading = {}  # bag -> AsyncResult of read_bag
        self.runs_by_bag = {}
        self.groups = {}  # push-experiment group key -> its runs as recorded
        self.submitted = set()  # group keys whose folds are evaluating or evaluated
        self.evaluating = []  # (signature, AsyncResult of _push_task)
        self.known = {}  # (signature, model label) -> points

    def add_bag(self, bag: Path):
        if bag not in self.reading and bag not in self.runs_by_bag:
            self.reading[bag] = self.pool.apply_async(self.read_bag, ((bag, self.plan),))

    def collect(self) -> int:
        """Take the finished reads and evaluations; returns how many finished."""
        finished = 0
        for bag, result in list(self.reading.items()):
            if result.ready():
                _, runs, error = result.get()
                if error:
                    raise FollowError(f"{bag}: {error}")
                del self.reading[bag]
                self.runs_by_bag[bag] = runs
                self.groups.update((k, v) for k, v in group_runs(runs).items()
                                   if _is_push_fold(k))
                finished += 1
        if finished:
            self._submit_ready_folds()
        for item in list(self.evaluating):
            signature, result = item
            if result.ready():
                _, model, points = result.get()
                self.known[(signature, model.label)] = points
                self.evaluating.remove(item)
                finished += 1
        return finished

    def _submit_ready_folds(self):
        """Evaluate every fold read so far that has test runs of its own or can share
        them (offline.share_test_runs over the groups read so far)."""
        shared = share_test_runs(dict(sorted(self.groups.items(), key=lambda kv: kv[0][:3])))
        for key, runs in shared.items():
            if key in self.submitted or not any(r.spec.role == protocol.TEST for r in runs):
                continue
            self.submitted.add(key)
            signature = (key[0], key[1], stream_signature(runs))
            if any(s == signature for s, _ in self.evaluating) or \
                    any(s == signature for s, _ in self.known):
                continue  # the same stream is evaluated already (a repeated fixed protocol)
            for model in self.models:
                self.evaluating.append((signature, self.pool.apply_async(
                    _push_task, ((key, runs, model, self.n_list),))))

    @property
    def busy(self) -> bool:
        return bool(self.reading or self.evaluating)

    def runs(self) -> list:
        """Every run read, bag by bag in the order of their paths."""
        return [run for bag in sorted(self.runs_by_bag) for run in self.runs_by_bag[bag]]


def follow_bags(list_path: Path, read_bag, models, n_list, workers: int = 2,
                plan=None, writer_alive=None) -> tuple[list[Path], list, dict]:
    """(bags, runs, known points) of every bag listed in ``list_path`` up to its ``END``
    line. ``read_bag((bag, plan))`` -> (bag, runs, error) runs on the workers like the
    folds; ``known`` is for ``offline.evaluate_push_groups``. ``writer_alive()`` (when given)
    says whether the process appending to the list still runs: once it has ended without
    the ``END`` line (killed), no bag will come and FollowError is raised instead of waiting
    for ever. Raises FollowError for a bag that cannot be read."""
    bag_list = BagList(list_path)
    with worker_pool(max(workers, 1)) as pool, Progress(1, "follow bags") as bar:
        evaluation = _Evaluation(pool, read_bag, models, n_list, plan)
        while not bag_list.ended or evaluation.busy:
            writer_ended = writer_alive is not None and not writer_alive()
            for bag in bag_list.new_entries():
                evaluation.add_bag(bag)
            if writer_ended and not bag_list.ended:
                raise FollowError(f"{list_path}: the process writing it ended before its "
                                  f"'{END_OF_LIST}' line; stopping")
            bar.total = max(1, len(evaluation.reading) + len(evaluation.runs_by_bag)
                            + len(evaluation.evaluating) + len(evaluation.known))
            done = evaluation.collect()
            if done:
                bar.advance(done)
            else:
                time.sleep(POLL_PERIOD)
    return sorted(evaluation.runs_by_bag), evaluation.runs(), evaluation.known

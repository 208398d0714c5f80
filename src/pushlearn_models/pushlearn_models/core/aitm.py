"""Adapted Instantaneous Topological Map (AITM), thesis §4.4.2, eqs. 4.8-4.18.

An incremental regression / classification learner in the style of River
(``learn_one``/``predict_one``). Every node holds an input vector w_in, an output vector w_out
and (with the linear-map improvement) a local linear map A (eq. 4.8). The network output
mixes the nearest nodes with the weights exp(-|x - w_in|^2 / sigma^2) (eq. 4.9/4.10 as in
the reference implementation: the printed eq. 4.10 drops the minus sign and the square).

Training a sample (x, y), in this order:

1. nearest n and second s (eq. 4.11) and the network output y_net(x) before adaptation;
2. the LLM adaptation of the winner (eq. 4.12; all rates 0 in the thesis);
3. edge n-s, pruning of n's edges by eq. 4.18, deletion of nodes left isolated;
4. if |y_net - y| > eps_ITM(|y|) (eqs. 4.13, 4.16): insert a node at (x, y) linked to n,
   unless |x - w_in^n| <= eps_max (eq. 4.14), where the winner's output moves halfway to y
   instead (eq. 4.15); ``insertion_factor`` > 1 asks for an error of that many eps_ITM
   (once the network holds ``insertion_factor_nodes`` nodes),
   ``insertion_threshold_max`` caps eps_ITM; a sample farther than ``insertion_reach``
   from the winner (before the adaptation) needs a node whatever its error;
5. the second winner is deleted when it lies closer than eps_max to the winner (classic ITM;
   the printed eq. 4.17 has the inequality reversed).

The first two samples always become nodes (an ITM needs a winner and a second), and the
network never deletes below two nodes. Classification stores the label as a 1-D output and
answers the nearest node's label truncated to an integer (no interpolation, §6.3); where
eq. 4.15 would average, the label moves halfway as in the reference implementation, or
(``label_absorption="replace"``) the winner takes the new label.

Node inputs live in a preallocated array that doubles when full, next to their squared
norms; deleted rows become holes (squared norm +inf, never a nearest node) that later
insertions reuse, so row numbers are stable. Brute-force search ranks nodes by
|w|^2 - 2 w.x (one matrix-vector product; the same order as |x - w|^2) and then measures the
chosen few exactly. Above ``index_min_nodes`` nodes the search uses a cell hash
(``_CellIndex``).
"""

from __future__ import annotations

import math

import numpy as np

from .arrays import finite_vector
from .config import AITMConfig, from_plain, to_plain

try:  # the C function np.einsum calls (optimize=False) without its Python-level argument
    # handling, which costs more than the sum itself on a few rows (~6 us per call measured)
    from numpy._core.multiarray import c_einsum as _einsum
except ImportError:
    _einsum = np.einsum

MODES = ("regression", "classification")
_INITIAL_CAPACITY = 64
_BOTH, _BOTH_SWAPPED = np.array((0, 1)), np.array((1, 0))  # rows of a two-node network


def _row_norms2(rows: np.ndarray) -> np.ndarray:
    """The squared Euclidean norm of every row."""
    return _einsum("ij,ij->i", rows, rows)


def insertion_threshold(output_norm: float, zero_output_exponent: int = 3,
                        ceiling: float | None = None) -> float:
    """eps_ITM = 10^d of eq. 4.16 for a target output of norm ``output_norm``, at most
    ``ceiling`` where one is given (``AITMConfig.insertion_threshold_max``).

    d = floor(log10 |y|) for |y| > 0, except d = -1 for the whole interval 1 <= |y| < 10
    (reference implementation; the printed text applies it to |y| = 1 only), and
    d = -k for |y| = 0 (k = ``zero_output_exponent``, footnote 13).
    """
    if not output_norm > 0:
        eps = 10.0 ** (-zero_output_exponent)
    elif 1.0 <= output_norm < 10.0:
        eps = 0.1
    else:
        eps = 10.0 ** math.floor(math.log10(output_norm))
    return eps if ceiling is None else min(eps, ceiling)


class AITM:
    """Adapted Instantaneous Topological Map for regression or classification (§4.4.2).

    ``AITM(input_dim, output_dim, mode="regression"|"classification", config=AITMConfig())``.
    Classification requires ``output_dim == 1`` and integer labels >= 0.
    """

    def __init__(self, input_dim: int, output_dim: int = 1, *, mode: str = "regression",
                 config: AITMConfig | None = None):
        if not isinstance(input_dim, int | np.integer) or input_dim < 1:
            raise ValueError(f"input_dim must be a positive integer, got {input_dim!r}")
        if not isinstance(output_dim, int | np.integer) or output_dim < 1:
            raise ValueError(f"output_dim must be a positive integer, got {output_dim!r}")
        if mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
        if mode == "classification" and output_dim != 1:
            raise ValueError("classification predicts one label: output_dim must be 1")
        config = AITMConfig() if config is None else config
        if config.input_scale and len(config.input_scale) != input_dim:
            raise ValueError(f"config.input_scale has {len(config.input_scale)} weights for "
                             f"{input_dim} input dimensions")
        self.input_dim = int(input_dim)
        self.output_dim = int(output_dim)
        self.mode = mode
        self.config = config
        self._classify = mode == "classification"
        self._scale = (np.asarray(config.input_scale, dtype=float) if config.input_scale
                       else None)
        self._inv_sigma2 = 1.0 / config.sigma**2
        self._eps_max2 = config.eps_max**2
        self._k = 1 if self._classify else config.neighbours
        self._linear = config.lr_linear > 0 and not self._classify
        self._adapts = config.lr_in > 0 or config.lr_out > 0 or self._linear
        self._allocate(_INITIAL_CAPACITY)
        self._n_updates = 0
        self._index: _CellIndex | None = None
        self._version = 0  # counts the changes that can change an answer (``version``)
        # (version, scaled input bytes, answer of ``_query``) of the last regression query
        self._last_query: tuple[int, bytes, tuple] | None = None

    # -- storage --------------------------------------------------------------------------

    def _allocate(self, capacity: int) -> None:
        self._w_in = np.zeros((capacity, self.input_dim))
        self._sq = np.full(capacity, np.inf)  # |w_in|^2; +inf marks a hole
        self._w_out = np.zeros((capacity, self.output_dim))
        self._a = np.zeros((capacity, self.output_dim, self.input_dim)) if self._linear else None
        # w_out - A w_in, so that y^i(x) = bias^i + A^i x costs one product (eq. 4.8)
        self._bias = np.zeros((capacity, self.output_dim)) if self._linear else None
        self._absorbed = np.zeros(capacity)  # samples each node's output averages ("mean")
        self._support = np.zeros(capacity)  # samples each node was learned from (``support``)
        self._edges: list[set[int]] = [set() for _ in range(capacity)]
        self._free: list[int] = []
        self._top = 0  # rows ever used; rows >= _top are unused
        self._n_nodes = 0

    def _grow(self) -> None:
        capacity = 2 * len(self._w_in)
        extra = capacity - len(self._w_in)
        self._w_in = np.vstack([self._w_in, np.zeros((extra, self.input_dim))])
        self._sq = np.concatenate([self._sq, np.full(extra, np.inf)])
        self._w_out = np.vstack([self._w_out, np.zeros((extra, self.output_dim))])
        if self._a is not None:
            self._a = np.concatenate(
                [self._a, np.zeros((extra, self.output_dim, self.input_dim))])
            self._bias = np.vstack([self._bias, np.zeros((extra, self.output_dim))])
        self._absorbed = np.concatenate([self._absorbed, np.zeros(extra)])
        self._support = np.concatenate([self._support, np.zeros(extra)])
        self._edges.extend(set() for _ in range(extra))

    def _insert(self, xs: np.ndarray, y: np.ndarray, a: np.ndarray | None = None) -> int:
        if self._free:
            row = self._free.pop()
        else:
            if self._top == len(self._w_in):
                self._grow()
            row = self._top
            self._top += 1
        self._w_in[row] = xs
        self._sq[row] = xs @ xs
        self._w_out[row] = y
        if self._a is not None:
            self._a[row] = 0.0 if a is None else a
            self._refresh_bias(row)
        self._absorbed[row] = 1.0
        self._support[row] = 1.0
        self._n_nodes += 1
        self._version += 1
        if self._index is not None:
            self._index.moved(row)
        elif self._n_nodes >= self.config.index_min_nodes:
            self._index = _CellIndex(self)
        return row

    def _refresh_bias(self, row: int) -> None:
        np.subtract(self._w_out[row], self._a[row] @ self._w_in[row], out=self._bias[row])

    def _delete(self, row: int) -> None:
        for other in self._edges[row]:
            self._edges[other].discard(row)
        self._edges[row].clear()
        self._w_in[row] = 0.0
        self._sq[row] = np.inf
        self._free.append(row)
        self._n_nodes -= 1
        self._version += 1
        if self._index is not None:
            self._index.deleted(row)

    def _connect(self, a: int, b: int) -> None:
        self._edges[a].add(b)
        self._edges[b].add(a)

    # -- queries --------------------------------------------------------------------------

    def _prepare_input(self, x) -> np.ndarray:
        xs = finite_vector(x, self.input_dim, "input")
        return xs * self._scale if self._scale is not None else xs

    def _nearest(self, xs: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Rows of the k nearest nodes (k <= number of nodes), nearest first, and their
        squared distances to xs (eq. 4.11)."""
        if self._index is not None:
            return self._index.nearest(xs, k)
        top = self._top
        if top == 2 and k == 2:  # two nodes, no holes (e.g. a push task's actuator model)
            d2 = _row_norms2(self._w_in[:2] - xs)
            if d2[0] != d2[1]:  # both are the winners, nearest first; ties as below
                return (_BOTH, d2) if d2[0] < d2[1] else (_BOTH_SWAPPED, d2[::-1])
        proxy = self._proxy(xs)
        if k == 2:  # the usual case: two arg-minima, no partition, no sort
            first = proxy.argmin()
            proxy[first] = np.inf
            rows = np.array((first, proxy.argmin()))
        elif k <= 4:  # k arg-minima are cheaper than a partition for small k
            picked = []
            for _ in range(k - 1):
                best = proxy.argmin()
                picked.append(best)
                proxy[best] = np.inf
            picked.append(proxy.argmin())
            rows = np.array(picked)
        else:
            rows = proxy.argpartition(k - 1)[:k]
        diff = self._w_in.take(rows, axis=0) - xs
        d2 = _row_norms2(diff)
        if k == 1:
            return rows, d2
        if k == 2:
            return (rows, d2) if d2[0] <= d2[1] else (rows[::-1], d2[::-1])
        order = np.argsort(d2, kind="stable")
        return rows[order], d2[order]

    def _proxy(self, xs: np.ndarray) -> np.ndarray:
        """|w|^2 - 2 w.x for every row in use: |x - w|^2 - |x|^2, ranks like the distance."""
        top = self._top
        return self._sq[:top] - 2.0 * (self._w_in[:top] @ xs)

    def _winner(self, xs: np.ndarray) -> int:
        """Row of the nearest node, for the queries that need no distance (one output
        neighbour): what ``_nearest(xs, 1)`` ranks first, without measuring it."""
        if self._index is not None:
            return int(self._index.nearest(xs, 1)[0][0])
        return int(self._proxy(xs).argmin())

    def _node_outputs(self, rows: np.ndarray, xs: np.ndarray) -> np.ndarray:
        """y^i(x) = w_out^i + A^i (x - w_in^i) for the given rows (eq. 4.8)."""
        if self._a is None:
            return self._w_out.take(rows, axis=0)
        return self._bias.take(rows, axis=0) + self._a.take(rows, axis=0) @ xs

    def _mix(self, outputs: np.ndarray, d2: np.ndarray,
             factors: np.ndarray | None = None) -> np.ndarray:
        """eq. 4.9 over node outputs, weights exp(-|x - w_in|^2 / sigma^2) (4.10), computed
        relative to the nearest (``d2[0]``) so that far queries do not underflow to 0/0;
        ``factors``: each node's weight times this (its support to the power
        ``support_exponent``: a node that won many samples, a steady push learned frame
        after frame, outweighs one inserted for a single sample, an impact, at about the
        same distance, as the samples themselves would in a kernel average)."""
        if factors is None:
            if len(d2) == 1:
                return outputs[0]
            if len(d2) == 2:  # the usual case, from floats (the same values, fewer calls)
                d2_first, d2_second = d2.tolist()
                far = np.exp((d2_first - d2_second) * self._inv_sigma2)  # the nearest's is 1
                return np.array((1.0, far)) @ outputs / (1.0 + far)
        weights = np.exp((d2[0] - d2) * self._inv_sigma2)
        if factors is not None:
            weights = weights * factors
        return weights @ outputs / np.add.reduce(weights)

    def _query(self, xs: np.ndarray) -> tuple:
        """Regression at xs (n_nodes >= 1): the rows of the max(2, k) nearest nodes and their
        squared distances, the outputs y^i(x) (eq. 4.8) of the k nearest and the network
        output (eq. 4.9). An unchanged network (same ``version``) asked at the same input
        gives the last answer again without searching."""
        key = xs.tobytes()
        last = self._last_query
        if last is not None and last[0] == self._version and last[1] == key:
            return last[2]
        rows, d2 = self._nearest(xs, min(max(2, self._k), self._n_nodes))
        mixed = len(rows) > self._k
        outputs = self._node_outputs(rows[: self._k] if mixed else rows, xs)
        answer = (rows, d2, outputs, self._mix(outputs, d2[: self._k] if mixed else d2))
        self._last_query = (self._version, key, answer)
        return answer

    def predict_one(self, x):
        """Regression: the output vector (zeros for an empty network). Classification: the
        label of the nearest node (0 for an empty network)."""
        xs = self._prepare_input(x)
        if self._n_nodes == 0:
            return 0 if self._classify else np.zeros(self.output_dim)
        if self._classify:
            return int(self._w_out[self._winner(xs), 0])
        if self._k == 1:  # the nearest node's output: the weight of eq. 4.10 is 1
            return self._node_outputs(np.array((self._winner(xs),)), xs)[0]
        rows, d2, outputs, mixed = self._query(xs)
        if self.config.support_exponent is None:
            return mixed.copy()
        used = len(outputs)
        return self._mix(outputs, d2[:used],
                         self._support.take(rows[:used]) ** self.config.support_exponent)

    # -- training -------------------------------------------------------------------------

    def _prepare_target(self, y) -> np.ndarray:
        if self._classify:
            label = y.item() if isinstance(y, np.ndarray) and y.size == 1 else y
            if (isinstance(label, bool) or not isinstance(label, int | np.integer)
                    or label < 0):
                raise ValueError(f"classification labels must be integers >= 0, got {y!r}")
            return np.array([float(label)])
        return finite_vector(np.reshape(y, -1), self.output_dim, "output")

    def learn_one(self, x, y) -> bool:
        """Train on one sample; True when a node was inserted."""
        xs = self._prepare_input(x)
        yv = self._prepare_target(y)
        self._n_updates += 1
        if self._n_nodes < 2:
            row = self._insert(xs, yv)
            if self._n_nodes == 2:
                self._connect(row, next(r for r in range(self._top)
                                        if r != row and self._sq[r] < np.inf))
            return True
        winner_output = None
        if self._classify:
            rows, d2 = self._nearest(xs, 2)
            n, s = rows.tolist()
            wrong = int(self._w_out[n, 0]) != int(yv[0])
            error = abs(self._w_out[n, 0] - yv[0])
        else:
            rows, d2, outputs, net_output = self._query(xs)
            n, s = rows[:2].tolist()
            wrong = False
            winner_output = outputs[0]
            miss = net_output - yv
            error = math.sqrt(miss @ miss)
        d2_winner, d2_second = d2[:2].tolist()
        gap2 = d2_winner
        if self._adapts and not error < self.config.adapt_tolerance:
            gap2 = self._adapt_winner(n, xs, yv, winner_output)
        self._connect(n, s)
        self._prune_edges(n, s)
        inserted = False
        factor = (self.config.insertion_factor
                  if self._n_nodes >= self.config.insertion_factor_nodes else 1.0)
        threshold = factor * insertion_threshold(
            math.sqrt(yv @ yv), self.config.zero_output_exponent,
            self.config.insertion_threshold_max)
        reach = self.config.insertion_reach
        needs_node = (wrong if self._classify and self.config.label_insertion
                      else error > threshold
                      or (reach is not None and d2_winner > reach * reach))
        if needs_node:
            if gap2 > self._eps_max2:  # eq. 4.14, after the adaptation
                a = self._a[n] if self._a is not None and self.config.inherit_linear_map \
                    else None
                self._connect(n, self._insert(xs, yv, a))
                inserted = True
            else:
                self._absorb(n, yv)
        if not inserted:
            self._support[n] += 1.0
        if self._n_nodes > 2 and self._second_too_close(n, s, gap2, d2_second):
            self._delete_second(n, s)
        return inserted

    def _second_too_close(self, n: int, s: int, gap2: float, d2_second: float) -> bool:
        """|w_in^n - w_in^s| < eps_max (step 5). The triangle inequality |w_n - w_s| >=
        |x - w_s| - |x - w_n| settles most cases without touching the arrays; the margin
        covers the rounding of the squared distances, so the answer is the exact test's."""
        apart_bound = math.sqrt(d2_second) - math.sqrt(gap2)
        eps_max = self.config.eps_max
        if apart_bound > eps_max + 1e-9 * (eps_max + math.sqrt(d2_second)):
            return False
        apart = self._w_in[n] - self._w_in[s]
        return apart @ apart < self._eps_max2

    def _adapt_winner(self, n: int, xs: np.ndarray, yv: np.ndarray,
                      output: np.ndarray | None = None) -> float:
        """LLM update of the winner (eq. 4.12); with ``linear_regularisation`` > 0 the A
        step is normalised by |x - w_in|^2 + delta^2 (regularised NLMS, bounded steps).
        ``output``: the winner's y^n(x) (eq. 4.8) where the caller has it. Returns
        |x - w_in^n|^2 after the update."""
        cfg = self.config
        self._version += 1
        offset = xs - self._w_in[n]
        gap2 = float(offset @ offset)
        if output is None:
            output = self._w_out[n] if self._a is None else self._bias[n] + self._a[n] @ xs
        error = yv - output
        if self._a is not None:
            norm2 = gap2 + cfg.linear_regularisation**2
            if norm2 > 0:
                a = self._a[n]  # a view: += then updates in place, no write-back
                a += (cfg.lr_linear / norm2) * np.multiply.outer(error, offset)
        if cfg.lr_out > 0 and not self._classify:  # a label is a category: never moved
            w_out = self._w_out[n]  # a view, updated in place
            w_out += cfg.lr_out * error
        if cfg.lr_in > 0:
            delta_in = cfg.lr_in * offset
            if self._a is not None:
                self._w_out[n] += self._a[n] @ delta_in
            self._w_in[n] += delta_in
            self._sq[n] = self._w_in[n] @ self._w_in[n]
            if self._index is not None:
                self._index.moved(n)
            offset = xs - self._w_in[n]
            gap2 = float(offset @ offset)
        if self._a is not None:
            self._refresh_bias(n)
        return gap2

    def _absorb(self, n: int, yv: np.ndarray) -> None:
        """The sample is too close to the winner for a new node (eq. 4.14): eq. 4.15 moves
        the winner's output halfway ("half"), "mean" keeps the running mean; a classifier
        moves its label halfway too or takes the new one (``label_absorption``)."""
        self._version += 1
        if self._classify and self.config.label_absorption == "replace":
            self._w_out[n] = yv
        elif self.config.close_update == "mean" and not self._classify:
            self._absorbed[n] += 1.0
            self._w_out[n] += (yv - self._w_out[n]) / self._absorbed[n]
        else:
            self._w_out[n] += 0.5 * (yv - self._w_out[n])
        if self._a is not None:
            self._refresh_bias(n)

    def _prune_edges(self, n: int, s: int) -> None:
        """eq. 4.18: drop edge (n, c) when (w_n - w_s) . (w_c - w_s) < 0, i.e. s lies inside
        the Thales sphere over n and c; neighbours left without edges are deleted."""
        others = [c for c in self._edges[n] if c != s]
        if not others:
            return
        w_n, w_s = self._w_in[n], self._w_in[s]
        dots = (self._w_in.take(others, axis=0) - w_s) @ (w_n - w_s)
        for c, dot in zip(others, dots.tolist(), strict=True):
            if dot < 0:
                self._edges[n].discard(c)
                self._edges[c].discard(n)
                if not self._edges[c] and self._n_nodes > 2:
                    self._delete(c)

    def _delete_second(self, n: int, s: int) -> None:
        """The second winner lies closer than eps_max to the winner: delete it, and delete
        its former neighbours (other than the winner) that are left isolated."""
        neighbours = [c for c in self._edges[s] if c != n]
        self._support[n] += self._support[s]  # its samples lie nearer the winner now
        self._delete(s)
        for c in neighbours:
            if not self._edges[c] and self._n_nodes > 2:
                self._delete(c)

    # -- introspection ----------------------------------------------------------------------

    @property
    def n_nodes(self) -> int:
        return self._n_nodes

    def support(self) -> np.ndarray:
        """Per node, in ``nodes()`` order, the samples it was learned from: the one it was
        inserted for, each it won since (adapted to or absorbed) and those of a too close
        second winner it replaced (eq. 4.17)."""
        return self._support[self._alive_rows()].copy()

    @property
    def n_updates(self) -> int:
        return self._n_updates

    @property
    def version(self) -> int:
        """Changes whenever a node is inserted, deleted, adapted or absorbs a sample — every
        change that can change an answer (edges alone cannot); equal versions of one network
        answer every query alike."""
        return self._version

    def _alive_rows(self) -> np.ndarray:
        return np.flatnonzero(self._sq[: self._top] < np.inf)

    def nodes(self) -> tuple[np.ndarray, np.ndarray]:
        """(inputs, outputs) of all nodes in row order, inputs in the caller's units."""
        rows = self._alive_rows()
        inputs = self._w_in[rows] / self._scale if self._scale is not None else \
            self._w_in[rows].copy()
        return inputs, self._w_out[rows].copy()

    def edges(self) -> list[tuple[int, int]]:
        """Edges as pairs of positions in ``nodes()``."""
        rows = self._alive_rows()
        position = {int(r): i for i, r in enumerate(rows)}
        return sorted((position[a], position[b]) for a in rows for b in self._edges[a]
                      if position[a] < position[b])

    def state_dict(self) -> dict:
        """Everything learned, as plain numpy arrays / numbers. Rows keep their numbers
        (holes included, ``alive`` marks nodes) so that a reloaded network continues
        bit-identically."""
        top = self._top
        edges = np.array([(a, b) for a in range(top) for b in sorted(self._edges[a]) if a < b],
                         dtype=np.int64).reshape(-1, 2)
        state = {
            "input_dim": self.input_dim,
            "output_dim": self.output_dim,
            "mode": self.mode,
            "config": to_plain(self.config),
            "n_updates": self._n_updates,
            "alive": self._sq[:top] < np.inf,
            "free_rows": np.array(self._free, dtype=np.int64),
            "w_in": self._w_in[:top].copy(),
            "squared_norms": np.where(self._sq[:top] < np.inf, self._sq[:top], 0.0),
            "w_out": self._w_out[:top].copy(),
            "absorbed": self._absorbed[:top].copy(),
            "support": self._support[:top].copy(),
            "edges": edges,
        }
        if self._a is not None:
            state["linear_maps"] = self._a[:top].copy()
            state["linear_offsets"] = self._bias[:top].copy()
        return state

    @classmethod
    def from_state_dict(cls, state: dict) -> AITM:
        """The AITM that ``state_dict`` described."""
        try:
            model = cls(int(state["input_dim"]), int(state["output_dim"]),
                        mode=str(state["mode"]),
                        config=from_plain(AITMConfig, dict(state["config"]), "aitm."))
            top = len(state["alive"])
            alive = np.asarray(state["alive"], dtype=bool).reshape(top)
            rows = {"w_in": model.input_dim, "squared_norms": None, "w_out": model.output_dim,
                    "absorbed": None}
            if "support" in state:  # a network saved before nodes counted it: one each
                rows["support"] = None
            arrays = {}
            for key, width in rows.items():
                shape = (top,) if width is None else (top, width)
                arrays[key] = np.asarray(state[key], dtype=float).reshape(shape)
                if not np.isfinite(arrays[key]).all():
                    raise ValueError(f"{key} must be finite")
            free = np.asarray(state["free_rows"], dtype=np.int64).reshape(-1)
            edges = np.asarray(state["edges"], dtype=np.int64).reshape(-1, 2)
            if sorted(free.tolist()) != np.flatnonzero(~alive).tolist():
                raise ValueError("free_rows must list exactly the rows that are not alive")
            if edges.size and (edges.min() < 0 or edges.max() >= top
                               or not alive[edges].all()):
                raise ValueError("an edge refers to a missing node")
            capacity = _INITIAL_CAPACITY
            while capacity < top:
                capacity *= 2
            model._allocate(capacity)
            model._w_in[:top] = arrays["w_in"]
            model._sq[:top] = np.where(alive, arrays["squared_norms"], np.inf)
            model._w_out[:top] = arrays["w_out"]
            model._absorbed[:top] = arrays["absorbed"]
            model._support[:top] = arrays.get("support", alive.astype(float))
            if model._a is not None:
                model._a[:top] = np.asarray(state["linear_maps"], dtype=float).reshape(
                    top, model.output_dim, model.input_dim)
                model._bias[:top] = np.asarray(state["linear_offsets"], dtype=float).reshape(
                    top, model.output_dim)
            for a, b in edges:
                model._connect(int(a), int(b))
            model._free = free.tolist()
            model._top = top
            model._n_nodes = int(alive.sum())
            model._n_updates = int(state["n_updates"])
        except (KeyError, TypeError, ValueError) as err:
            raise ValueError(f"invalid AITM state: {err}") from err
        if model._n_nodes >= model.config.index_min_nodes:
            model._index = _CellIndex(model)
        return model


def _brute_force_nearest_d2(d2: np.ndarray, k: int):
    """Positions of the k smallest squared distances, smallest first, and their values."""
    if k == 1:
        best = np.array([int(np.argmin(d2))])
    elif k >= len(d2):
        best = np.argsort(d2, kind="stable")[:k]
    else:
        part = np.argpartition(d2, k - 1)[:k]
        best = part[np.argsort(d2[part], kind="stable")]
    return best, d2[best]


class _CellIndex:
    """Cell hash for the nearest-node search of large networks (issue 4/8: query cost
    sublinear in the number of nodes beyond ``index_min_nodes``).

    Nodes are hashed by their cell on the ``index_dims`` input dimensions of largest
    spread; cells are sized so that about ``_NODES_PER_CELL`` nodes would share one if the
    nodes filled the bounding box. For every occupied cell the build stores the rows of the
    block of 3^m cells around it, so a query is one dict look-up plus exact distances to
    those rows. The answer is exact: when the k-th best distance exceeds the distance from
    the query to the block's border (a projection never increases a distance), or the query
    lies outside every block, the search falls back to brute force. Rows inserted, moved
    or reused since the build sit in a short list that every query also scans; the hash is
    rebuilt when that list exceeds 64 + 4 sqrt(n) rows (amortised O(log n) per insertion).
    """

    _NODES_PER_CELL = 4.0

    def __init__(self, net: AITM):
        self._net = net
        self.rebuild()

    def rebuild(self) -> None:
        net = self._net
        rows = net._alive_rows()
        points = net._w_in[rows]
        dims = min(net.config.index_dims, net.input_dim)
        spread = points.max(axis=0) - points.min(axis=0)
        self._dims = np.sort(np.argsort(-spread, kind="stable")[:dims])
        cells_per_dim = max(1.0, (len(rows) / self._NODES_PER_CELL) ** (1.0 / dims))
        cell = spread[self._dims] / cells_per_dim
        self._cell = np.where(cell > 0, cell, 1.0)
        self._origin = points[:, self._dims].min(axis=0)
        coords = np.floor((points[:, self._dims] - self._origin) / self._cell).astype(np.int64)
        self._cmax = coords.max(axis=0)
        width = int(self._cmax.max()) + 3  # keys of coords -1 .. max + 1 stay unique
        self._strides = width ** np.arange(dims, dtype=np.int64)
        keys = (coords + 1) @ self._strides
        order = np.argsort(keys, kind="stable")
        cell_keys, starts, counts = np.unique(keys[order], return_index=True,
                                              return_counts=True)
        members = {int(k): rows[order[a: a + c]]
                   for k, a, c in zip(cell_keys, starts, counts, strict=True)}
        block = np.stack(np.meshgrid(*[np.arange(-1, 2)] * dims, indexing="ij"),
                         axis=-1).reshape(-1, dims) @ self._strides
        self._blocks = {}
        for key in members:
            parts = [members[k] for k in (key + block).tolist() if k in members]
            self._blocks[key] = np.concatenate(parts)
        self._valid = np.zeros(len(net._w_in), dtype=bool)
        self._valid[rows] = True
        self._recent: list[int] = []
        self._recent_set: set[int] = set()
        self._recent_limit = 64 + 4 * int(math.sqrt(len(rows)))

    def moved(self, row: int) -> None:
        """``row`` was inserted, reused or its input changed."""
        if row < len(self._valid):
            self._valid[row] = False
        if row not in self._recent_set:
            self._recent.append(row)
            self._recent_set.add(row)
            if len(self._recent) > self._recent_limit:
                self.rebuild()

    def deleted(self, row: int) -> None:
        if row < len(self._valid):
            self._valid[row] = False
        if row in self._recent_set:
            self._recent_set.discard(row)
            self._recent.remove(row)

    def nearest(self, xs: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
        net = self._net
        q = (xs[self._dims] - self._origin) / self._cell
        cell = np.floor(q)
        inside = (cell >= 0).all() and (cell <= self._cmax).all()  # else keys could alias
        block = self._blocks.get(int((cell + 1.0) @ self._strides)) if inside else None
        if block is not None:
            rows = block[self._valid[block]]
            if self._recent:
                rows = np.concatenate([rows, self._recent])
            if len(rows) >= k:
                diff = net._w_in[rows] - xs
                d2 = _row_norms2(diff)
                best, best_d2 = _brute_force_nearest_d2(d2, k)
                # distance from the query to the border of its block of cells
                gap = float((np.minimum(q - cell + 1.0, cell + 2.0 - q) * self._cell).min())
                if best_d2[-1] <= gap * gap:
                    return rows[best], best_d2
        top = net._top
        diff = net._w_in[:top] - xs
        d2 = np.where(net._sq[:top] < np.inf, _row_norms2(diff), np.inf)
        best, best_d2 = _brute_force_nearest_d2(d2, k)
        return best, best_d2

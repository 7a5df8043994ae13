"""What the section can move: the range of each response over the design box.

The responses are evaluated (same beam and responses models as the optimisation) on the
4-factor Box-Behnken design with one centre point (25 designs, the paper's surrogate sample
plan) plus the 16 corners of the box (41 designs). Box-Behnken alone never visits a corner,
and the extremes of mass and stiffness are at corners. For each response the report gives
its min, max and span, the span relative to the target's scale (|target| or the floor, the
same denominator as the weight), and the smallest deviation from the target reached by any
sampled design.
"""

from __future__ import annotations

import itertools
from dataclasses import asdict, dataclass

import numpy as np

from twistbeam.optimise.cases import ResolvedCase
from twistbeam.optimise.problem import EvaluationPool, RawEvaluation


def box_sample() -> np.ndarray:
    """Box-Behnken (4 factors, 1 centre point; 25 rows) plus the 16 corners, normalised."""
    from pyDOE3 import bbdesign

    bb = np.asarray(bbdesign(4, center=1), dtype=float)
    corners = np.array(list(itertools.product((-1.0, 1.0), repeat=4)))
    return np.vstack([bb, corners])


@dataclass
class ResponseRange:
    """Range of one response over the sample (unit in `unit`)."""

    name: str
    unit: str
    target: float
    weight: float
    min: float
    max: float
    baseline: float
    best_abs_deviation: float  # min over the sample of |r - target|
    argmin_u: list[float]  # normalised design reaching the minimum of the response
    argmax_u: list[float]

    @property
    def span(self) -> float:
        return self.max - self.min

    @property
    def weighted_span(self) -> float:
        """w * (max - min): how much this term of f2 can change over the box [-]."""
        return self.weight * self.span

    @property
    def target_inside(self) -> bool:
        return self.min <= self.target <= self.max

    def as_dict(self) -> dict:
        d = asdict(self)
        d.update(span=self.span, weighted_span=self.weighted_span,
                 target_inside=self.target_inside)
        return d


def response_ranges(pool: EvaluationPool, case: ResolvedCase, baseline: RawEvaluation,
                    U: np.ndarray | None = None) -> tuple[list[ResponseRange], np.ndarray,
                                                          list[RawEvaluation]]:
    """Ranges of the case's responses over the sample U (default `box_sample()`)."""
    U = box_sample() if U is None else U
    raws = pool.map(U)
    ok = [r for r in raws if r.ok]
    if not ok:
        raise ValueError("response_ranges: no design of the sample could be evaluated")
    out = []
    for name, unit, t, w in zip(case.names, case.units, case.targets, case.weights,
                                strict=True):
        v = np.array([r.responses[name] for r in ok])
        out.append(ResponseRange(
            name=name, unit=unit, target=t, weight=w, min=float(v.min()), max=float(v.max()),
            baseline=float(baseline.responses[name]),
            best_abs_deviation=float(np.min(np.abs(v - t))),
            argmin_u=list(ok[int(np.argmin(v))].u), argmax_u=list(ok[int(np.argmax(v))].u)))
    return out, U, raws

"""Convert a tabulated twist spring to the paper's Equation 1 form (least squares).

Needed because the multibody chain's 'table' springs currently crash Exudyn for beams with
several hinges (reported to the kc branch); Eq. 1 is the paper's own form, so the study runs
the lumped model with Eq. 1 springs fitted to the table. Units SI (rad, N m).
"""

from __future__ import annotations

import numpy as np

from twistbeam.lumped.beam import LumpedBeam, TwistSpring


def table_to_eq1(t: TwistSpring, c1_frac: float = 0.1, c2_frac: float = 0.3) -> TwistSpring:
    """Eq. 1 fit of a table spring: k = initial stiffness, (a, b) = log-log least squares over
    the table beyond c2; c1, c2 = fractions of the table's last angle."""
    if t.kind == "eq1":
        return t
    th = np.asarray(t.angles)
    M = np.asarray(t.moments)
    k = t.initial_stiffness
    c1, c2 = c1_frac * th[-1], c2_frac * th[-1]
    x = np.linspace(c2, th[-1], 20)
    y = t.moment(x)
    b, loga = np.polyfit(np.log(x), np.log(y), 1)
    if not np.all(np.isfinite([b, loga])) or M[-1] <= 0:
        raise ValueError("twist spring table: rule 'positive moments for the Eq. 1 fit'")
    return TwistSpring(kind="eq1", k=k, a=float(np.exp(loga)), b=float(b), c1=c1, c2=c2)


def with_eq1_springs(beam: LumpedBeam) -> LumpedBeam:
    """The same beam with every twist spring in Eq. 1 form."""
    hinges = [h.model_copy(update={"twist": table_to_eq1(h.twist)}) for h in beam.hinges]
    return beam.model_copy(update={"hinges": hinges})

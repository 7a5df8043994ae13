"""The lumped chain against Euler-Bernoulli beam theory, and its convergence rate in n.

Reference: the cantilever of length a under a tip force F (Gere & Timoshenko, Mechanics of
Materials, cantilever tables): tip deflection F a^3 / (3 E I), tip rotation F a^2 / (2 E I).
The chain is the beam-theory LumpedBeam (`twistbeam.lumped.theory`: hinge springs E I / l at
the link boundaries) in the half-beam bending test (`twistbeam.lumped.chain_statics`). A chain
of rigid links with concentrated hinge compliance integrates the curvature by the trapezoidal
rule, so its tip rotation is exact and its tip deflection converges as n^-2; the rate is
fitted on a log-log scale, not read off one ratio.
"""

from __future__ import annotations

import numpy as np
import pytest

from twistbeam.design import DESIGN_SPACE
from twistbeam.lumped import theory
from twistbeam.lumped.chain_statics import bending_tip
from twistbeam.section import Section

NS = (6, 12, 24, 48)


def test_chain_cantilever_converges_at_second_order(monkeypatch):
    design = DESIGN_SPACE.from_normalised([0.4, -0.3, 0.2, -0.5])
    sec = Section(design)
    # one section for every n (its properties take seconds; they do not depend on n)
    monkeypatch.setattr(theory, "Section", lambda *args, **kw: sec)
    beams = {n: theory.theory_lumped_beam(design, n=n) for n in NS}
    a, F = sec.template.length / 2, 1000.0
    for case, inertia, sign in (("bend_fz", "Ix", 1.0), ("bend_fx", "Iz", -1.0)):
        EI = sec.material.E * getattr(sec.properties, inertia)  # a +x force: tip about -z
        err_d, err_r = [], []
        for n in NS:
            d, r = bending_tip(beams[n], case, np.array([F]))
            err_d.append(abs(d[0] / (F * a**3 / (3 * EI)) - 1))
            err_r.append(abs(r[0] / (sign * F * a**2 / (2 * EI)) - 1))
        assert max(err_r) < 1e-12, case  # rotation: exact for every n
        slope = np.polyfit(np.log(NS), np.log(err_d), 1)[0]
        assert slope == pytest.approx(-2.0, abs=0.05), (case, slope)
        # n = 24 (the default): 0.35 % (measured: exactly 2 / n^2)
        assert err_d[NS.index(24)] == pytest.approx(2 / 24**2, rel=1e-6), case

"""The web app's 3-D pose of a vehicle the Exudyn reference does not model (a progressive pivot
bush, stops, a spring table, a curb, a junction: `kc.needs_chain_solver`) comes from the chain
solver (`DesignEngine._chain_pose`), as every pose of the app's default chain-solver K&C. Checked
against the Exudyn pose on the baseline vehicle, which both can solve: the drawn suspension is
the same, and the very equilibrium a fresh chain model solves; a progressive-bush vehicle,
which the Exudyn pose refuses, is drawn at the imposed stroke."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from tolerances import NEWTON_MBS

from twistbeam.suspension.template import baseline_template, template_from_dict

pytestmark = pytest.mark.mbs


def _beam_model(design):
    from twistbeam.lumped.theory import theory_lumped_beam

    return theory_lumped_beam(design, n=12)  # n = 12: a fast, real beam


def _engine(template):
    from twistbeam.webapp.engine import DesignEngine

    return DesignEngine(beam_model=_beam_model, model_name="theory n=12", template=template)


def test_the_chain_pose_draws_what_the_exudyn_pose_draws() -> None:
    """The app's pose (`DesignEngine.pose`: the K&C's own chain model, whose opposite-stroke
    grid has the +-40 mm states already) draws what the Exudyn reference draws, and is the
    very equilibrium a fresh chain model solves (each state's Newton run is its own)."""
    from twistbeam.webapp.shapes import suspension_shape

    e = _engine(baseline_template())
    res = e.baseline
    for mode in ("opposite", "parallel"):
        exu = e.exudyn_pose(res, 0.04, mode)
        chain = e.pose(res, 0.04, mode)
        a = suspension_shape(e.template, res.design, res.beam, exu)
        b = suspension_shape(e.template, res.design, res.beam, chain)
        for la, lb in zip(a.lines, b.lines, strict=True):
            assert la.group == lb.group
            # two Newton solves of the same equations agree to the Newton tolerance of the
            # suspension's size (~1.5 m = 1500 mm): 1.5e-3 mm
            np.testing.assert_allclose(lb.points, la.points, rtol=0, atol=NEWTON_MBS * 1500)
        kc_model, e._model = e._model, None  # a model of its own for the next pose
        try:
            fresh = e._chain_pose(res.beam, 0.04, mode)
        finally:
            e._model = kc_model
        # the same equations, the same start, the same iterations: the same bits
        np.testing.assert_array_equal(chain.link_pos, fresh.link_pos)
        np.testing.assert_array_equal(chain.link_rot, fresh.link_rot)
        for s in ("left", "right"):
            np.testing.assert_array_equal(chain.arm_pos[s], fresh.arm_pos[s])


def test_a_progressive_bush_vehicle_is_drawn_at_the_stroke() -> None:
    d = baseline_template().model_dump()
    d["right"] = None
    d["left"]["pivot"]["progressive"] = {
        "axial": {"deflection_mm": [0, 1, 2, 3], "force_N": [0, 400, 800, 1400]}}
    t = template_from_dict(d, "progressive")
    e = _engine(t)
    for mode, right in (("opposite", -1.0), ("parallel", 1.0)):
        pose = e.pose(SimpleNamespace(beam=e.baseline.beam), 0.03, mode)  # type: ignore[arg-type]
        dz = {s: pose.arm_pos[s][2] - pose.arm_ref[s][2] for s in ("left", "right")}
        # the wheel-centre driver holds z to the solver's round-off
        assert dz["left"] == pytest.approx(0.03, abs=1e-9)
        assert dz["right"] == pytest.approx(0.03 * right, abs=1e-9)
        assert pose.link_pos.shape == (e.baseline.beam.n, 3)

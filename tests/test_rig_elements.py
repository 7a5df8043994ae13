"""The rig's nonlinear elements (`twistbeam.suspension.rig_elements`) against their limit
cases: a stop whose gap is never reached changes nothing (bitwise); a linear spring table is
the linear spring of its slope; a linear stop with no gap is an extra spring of its rate on its
side of the travel only; the chain solver's analytic tangent of the element equals its
central differences; bad tables refused with field, value and rule."""

from __future__ import annotations

import numpy as np
import pytest
from tolerances import NEWTON_MBS

from twistbeam.errors import InputError
from twistbeam.suspension.kc import KCSettings, parallel_stroke
from twistbeam.suspension.template import baseline_template, template_from_dict

pytestmark = pytest.mark.mbs
SETTINGS = KCSettings(strength=None, stroke_step=0.01)  # +-40 mm in 10 mm steps: 9 points


@pytest.fixture(scope="module")
def beam():
    from twistbeam.design import DESIGN_SPACE
    from twistbeam.lumped.theory import theory_lumped_beam

    return theory_lumped_beam(DESIGN_SPACE.baseline(), n=12)  # n = 12: a fast, real beam


def _with(**side_extra) -> object:
    """The baseline vehicle (SI) with the given blocks on both sides; `spring` entries
    update the coil spring."""
    d = baseline_template().model_dump()
    for s in ("left", "right"):
        if d.get(s) is None:
            continue
        for k, v in side_extra.items():
            if k == "spring":
                d[s]["spring"].update(v)
            else:
                d[s][k] = v
    return template_from_dict(d, "test")


def _parallel(template, beam):
    from twistbeam.suspension.chain_solver import ChainSuspension

    return parallel_stroke(ChainSuspension(template, beam), SETTINGS)


def _linear(rate_N_per_mm: float, upto_mm: float = 200.0) -> dict:
    return {"compression_mm": [0.0, upto_mm], "force_N": [0.0, rate_N_per_mm * upto_mm]}


def _arrays(res) -> np.ndarray:
    return np.array([getattr(res.wheels[s], q) for s in ("left", "right")
                     for q in ("toe", "camber", "spindle_x", "wc_y", "force_z")])


def test_a_stop_never_reached_changes_nothing(beam, monkeypatch) -> None:
    from twistbeam.suspension.chain_solver import ChainSuspension
    from twistbeam.suspension.rig import run_suite

    far = {"gap_mm": 150.0, **_linear(500.0)}  # beyond the +-40 mm stroke at any ratio
    # both runs by the same Newton code (with the elements the solver runs its numpy-batched
    # form; without, by default, the compiled one, equal to round-off only)
    monkeypatch.setattr(ChainSuspension, "compiled_newton", False)
    base = run_suite(beam, baseline_template(), SETTINGS)
    stops = run_suite(beam, _with(bump_stop=far, rebound_stop=far), SETTINGS)
    # the element adds exact zeros to the wrench and the tangent: the same bytes
    assert stops.metrics.model_dump() == base.metrics.model_dump()
    assert stops.to_dict()["curves"] == base.to_dict()["curves"]


def test_a_linear_spring_table_is_the_linear_spring_of_its_slope(beam) -> None:
    t0 = baseline_template()
    k = t0.left.spring.rate  # [N/m]
    k2 = 1.4 * k
    L = [200.0, 300.0, 400.0]  # [mm]; force falls 1 N per (1 / k2) mm of extension
    table = {"length_mm": L, "force_N": [k2 * 1e-3 * (420.0 - x) for x in L],
             "design_length_mm": 310.0}
    got = _arrays(_parallel(_with(spring={"table": table}), beam))
    d = t0.model_dump()
    for s in ("left", "right"):
        if d.get(s):
            d[s]["spring"]["rate"] = k2
    want = _arrays(_parallel(template_from_dict(d, "k2"), beam))
    # two Newton solves of the same equations (PCHIP of collinear points is that line): they
    # agree to the solver's convergence, far below the 40 % rate change (~1e3 N at 40 mm)
    scale = np.abs(want).max(axis=1, keepdims=True)
    assert np.abs(got - want).max() <= NEWTON_MBS * scale.max()
    assert np.allclose(got, want, rtol=0, atol=NEWTON_MBS * float(scale.max()))
    # and a table of the file's own rate is the file's linear spring
    same = {**table, "force_N": [k * 1e-3 * (420.0 - x) for x in L]}
    base = _arrays(_parallel(t0, beam))
    assert np.allclose(_arrays(_parallel(_with(spring={"table": same}), beam)), base,
                       rtol=0, atol=NEWTON_MBS * float(np.abs(base).max()))


@pytest.mark.parametrize("which", ["bump_stop", "rebound_stop"])
def test_a_linear_stop_without_gap_is_a_spring_on_its_side_only(beam, which) -> None:
    t0 = baseline_template()
    ks = 30.0  # [N/mm] the stop's rate
    stop = _arrays(_parallel(_with(**{which: {"gap_mm": 0.0, **_linear(ks)}}), beam))
    soft = _arrays(_parallel(t0, beam))
    d = t0.model_dump()
    for s in ("left", "right"):
        if d.get(s):
            d[s]["spring"]["rate"] += ks * 1e3
    stiff = _arrays(_parallel(template_from_dict(d, "stiff"), beam))
    s = SETTINGS.grid
    on = s > 0 if which == "bump_stop" else s < 0
    tol = NEWTON_MBS * float(np.abs(stiff).max())  # two converged solves (see above)
    assert np.allclose(stop[:, on], stiff[:, on], rtol=0, atol=tol)
    assert np.allclose(stop[:, ~on], soft[:, ~on], rtol=0, atol=tol)
    assert np.abs(stiff[:, on] - soft[:, on]).max() > 1e4 * tol  # the check can fail


def test_the_element_tangent_is_its_derivative(beam) -> None:
    from twistbeam.suspension.chain_solver import ChainSuspension, exp_so3
    from twistbeam.suspension.rig_elements import axial_tangent, axial_wrench

    curve = {"gap_mm": 2.0, "compression_mm": [0, 10, 30], "force_N": [0, 400, 3000]}
    m = ChainSuspension(_with(bump_stop=curve), beam)
    e = m._axial["left"]
    assert e is not None
    rng = np.random.default_rng(1)
    X = m.g.X0[m.g.body["left"]] + np.array([[0.0, 0.0, 0.012]]) + 1e-3 * rng.normal(size=3)
    R = exp_so3(0.02 * rng.normal(size=(1, 3)))
    T = axial_tangent(e, X, R)[0]
    h = 1e-7  # [m, rad]: truncation ~h^2 of curvatures ~1e5 N/m^2, round-off ~1e-9 of g
    fd = np.zeros((6, 6))
    for j in range(6):
        dx = np.zeros((1, 6))
        dx[0, j] = h
        Wp = axial_wrench(e, X + dx[:, :3], exp_so3(dx[:, 3:]) @ R)[0]
        Wm = axial_wrench(e, X - dx[:, :3], exp_so3(-dx[:, 3:]) @ R)[0]
        fd[:, j] = (Wp - Wm) / (2 * h)
    assert np.allclose(T, fd, rtol=1e-5, atol=1e-5 * np.abs(T).max())


@pytest.mark.parametrize(("block", "match"), [
    ({"bump_stop": {"gap_mm": 5, "compression_mm": [1, 2], "force_N": [0, 9]}},
     "the table starts at contact"),
    ({"bump_stop": {"gap_mm": 5, "compression_mm": [0, 2, 1], "force_N": [0, 9, 20]}},
     r"compression_mm\[2\] = 1 after 2: rule 'strictly increasing'"),
    ({"rebound_stop": {"gap_mm": -1, "compression_mm": [0, 2], "force_N": [0, 9]}},
     "gap_mm"),
    ({"spring": {"table": {"length_mm": [200, 300], "force_N": [100, 500],
                           "design_length_mm": 250}}}, "strictly increasing"),
    ({"spring": {"table": {"length_mm": [200, 300], "force_N": [500, 100],
                           "design_length_mm": 350}}}, "inside the table"),
])
def test_bad_tables_are_refused_with_field_and_rule(block, match) -> None:
    with pytest.raises(InputError, match=match) as e:
        _with(**block)
    assert "\n" not in str(e.value)


def test_the_exudyn_reference_refuses_what_it_does_not_model(beam) -> None:
    from twistbeam.suspension.model import SuspensionModel

    with pytest.raises(InputError, match="rule 'the chain solver"):
        SuspensionModel(_with(bump_stop={"gap_mm": 5, **_linear(10.0)}), beam)

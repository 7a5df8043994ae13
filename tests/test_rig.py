"""The K&C rig suite (`twistbeam.suspension.rig`) against closed-form limits, mirror symmetry
and its sign conventions (docs/suspension.md section 10)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from beam_theory import beam_theory_beam
from rig_closed_form import closed_form_metrics
from rig_linear import LinearAxle
from tolerances import NEWTON_MBS, ROUNDOFF, SAME_SOLVE

from twistbeam.suspension.template import baseline_template, template_from_dict

mbs = pytest.mark.mbs
STIFF = 1e4
# +-10 mm on a 2.5 mm grid: the linear range, where the closed forms hold
SMALL = dict(stroke_max=0.01, stroke_step=0.0025)
# absolute tolerance by unit (a metric that is zero in a limit), else 1 % of the closed form
ATOL = {"N/mm": 1e-3, "deg/mm": 2e-5, "mm/mm": 1e-4, "%": 0.05, "mm": 1.0, "N m/deg": 1.0,
        "deg/deg": 2e-3, "deg/kN": 2e-4, "mm/kN": 1e-3, "deg/100 N m": 1e-4}
RTOL = 0.01


def _scaled_bushings(scale: float, rot_scale: float | None = None):
    d = baseline_template().model_dump()
    for side in ("left", "right"):
        p = d[side]["pivot"]
        p["translational"] = [x * scale for x in p["translational"]]
        p["rotational"] = [x * (scale if rot_scale is None else rot_scale)
                           for x in p["rotational"]]
    return template_from_dict(d)


def _suite(beam, template, **kw):
    from twistbeam.suspension.kc import KCSettings
    from twistbeam.suspension.model import SuspensionModel
    from twistbeam.suspension.rig import run_suite

    model = SuspensionModel(template, beam)
    return run_suite(model, settings=KCSettings(**{**SMALL, **kw})), model


def _check_limit(metrics: dict, closed: dict) -> None:
    from twistbeam.suspension.rig import RIG_METRICS

    bad = []
    for name, ref in closed.items():
        unit = RIG_METRICS[name].unit
        tol = max(ATOL[unit], RTOL * abs(ref))
        if abs(metrics[name] - ref) > tol:
            bad.append(f"{name}: rig {metrics[name]:.6g}, closed form {ref:.6g} (tol {tol:.2g})")
    assert not bad, "\n".join(bad)


def test_closed_form_instant_centre_is_the_pivot_for_rigid_bushings() -> None:
    """The closed form itself: a rigid axle on (nearly) rigid bushings turns about the line
    through the bushing centres, so the side-view instant centre is the pivot and the wheel
    centre recedes by -r_z / r_x per unit stroke."""
    t = _scaled_bushings(1e6, 1.0)
    cf = closed_form_metrics(LinearAxle(t, "weld", np.zeros(3)))
    c = t.left.pivot.centre
    assert cf["side_view_ic_x_mm"] == pytest.approx(c[0] * 1e3, abs=0.05)
    assert cf["side_view_ic_z_mm"] == pytest.approx(c[2] * 1e3, abs=0.05)
    assert cf["recession_mm_per_mm"] == pytest.approx(c[2] / c[0], rel=1e-3)
    # -1 exactly only for infinitely stiff bushings: at 1e6 x the baseline's rates (~1e12 N/m
    # against ~3e4 N/m of spring) the linear solve carries the stiffness ratio ~1e8 times
    # double rounding 2.2e-16, ~2e-8, and the finite bushings leave ~2e-9 (measured
    # -0.9999999976): 1e-6 covers both with margin and still fails any real coupling.
    assert cf["roll_camber_deg_per_deg"] == pytest.approx(-1.0, abs=1e-6)


@mbs
def test_rigid_axle_limit_every_metric() -> None:
    """Beam hinges x 1e4 (bushings 10x softer, so that the beam is rigid relative to them):
    every rig metric equals the rigid-axle closed form (tests/rig_linear.py)."""
    t = _scaled_bushings(0.1)
    beam = beam_theory_beam(scale={"kx": STIFF, "kz": STIFF, "ky": STIFF})
    res, model = _suite(beam, t)
    assert model.retries == 0
    ax = LinearAxle(t, "weld", np.asarray(t.beam_origin))
    cf = closed_form_metrics(ax)
    _check_limit(res.metrics.model_dump(), cf)
    # non-trivial values in this limit
    assert cf["roll_camber_deg_per_deg"] == pytest.approx(-1.0)
    assert cf["single_other_camber_deg_per_mm"] > 0.03
    assert abs(cf["lateral_steer_deg_per_kN"]) > 1.0


@mbs
def test_free_twist_trailing_arm_limit_every_metric() -> None:
    """Beam rigid in bending, twist springs x 1e-3: the two arms are joined by a revolute
    joint along the hinge line; every rig metric equals that closed form."""
    t = baseline_template()
    beam = beam_theory_beam(scale={"kx": STIFF, "kz": STIFF, "ky": 1e-3})
    res, _ = _suite(beam, t)
    axis = np.asarray(t.beam_origin) + np.asarray(beam.hinges[0].point)
    cf = closed_form_metrics(LinearAxle(t, "revolute", axis))
    _check_limit(res.metrics.model_dump(), cf)
    assert abs(cf["roll_steer_deg_per_deg"]) > 0.02
    assert abs(cf["single_toe_deg_per_mm"]) > 1e-3


@pytest.fixture(scope="module")
def baseline_suite():
    return _suite(beam_theory_beam(), baseline_template())


@mbs
@pytest.mark.parametrize("bushing_scale", [1e3, 1.0], ids=["rigid bushings", "vehicle's"])
def test_force_roll_centre_equals_the_kinematic_one(bushing_scale) -> None:
    """The lateral-force-method roll centre (pad force change per lateral force, same
    direction) against the kinematic one (lateral contact-patch motion per wheel travel in
    opposite travel), two different tests of the rig. For rigid bushings the axle is a
    mechanism and virtual work makes them equal; for any linear elastic axle they are equal
    too (Maxwell-Betti: the pad force per contact-patch force with the pad held equals minus
    the contact-patch motion per pad travel with the force zero; the mirror turns the
    single-wheel terms into the opposite-travel slope), so the vehicle's compliant bushings
    are checked as well. What may differ is second order in the amplitudes: (10 mm / track
    725 mm)^2 = 2e-4 of the height from the travel, less from the 1 kN load (bushing
    deflection / lever); 1e-3 of the height allows 5x that, while a wrong lever (the wheel
    centre instead of the contact patch: 300 mm) or a lost factor 2 is off by > 50 %."""
    from twistbeam.suspension.kc import KCSettings
    from twistbeam.suspension.model import SuspensionModel
    from twistbeam.suspension.rig import rig_responses

    model = SuspensionModel(_scaled_bushings(bushing_scale, 1.0), beam_theory_beam())
    r = rig_responses(model, ["roll_centre_height_mm", "force_roll_centre_height_mm"],
                      KCSettings(**SMALL, strength=None))
    kin, force = r["roll_centre_height_mm"], r["force_roll_centre_height_mm"]
    assert kin > 100.0  # a twist beam's roll centre sits well above the ground (~200 mm)
    assert force == pytest.approx(kin, rel=1e-3), (kin, force)


@mbs
def test_mirror_symmetry(baseline_suite) -> None:
    """Symmetric loads give equal wheels, antisymmetric loads opposite ones; single-wheel
    travel of the right wheel mirrors that of the left."""
    from twistbeam.suspension.kc import KCSettings
    from twistbeam.suspension.rig import _curves

    res, model = baseline_suite
    for test in ("braking", "traction"):
        w = res.forces[test].wheels
        for q in ("toe", "camber", "spindle_x", "force_z"):
            a, b = getattr(w["left"], q), getattr(w["right"], q)
            assert np.abs(a - b).max() <= 1e-5 * max(np.abs(a).max(), 1e-9), (test, q)
        assert np.abs(w["left"].wc_y + w["right"].wc_y).max() < 1e-9
    # the mirror image of +M_z on both wheels is -M_z on both: toe_L(+M) = toe_R(-M)
    from twistbeam.suspension.model import WheelLoads

    M = res.settings.aligning_torque
    P = res.settings.force_points
    neg = _curves(model, model.solve((0.0, 0.0, P), (0.0, 0.0, P), test="aligning -M",
                                     loads={n: WheelLoads(torque=(0.0, 0.0, -M))
                                            for n in ("left", "right")}))
    w = res.forces["aligning"].wheels
    for a, b in (("left", "right"), ("right", "left")):
        for q in ("toe", "camber"):
            x, y = getattr(w[a], q), getattr(neg[b], q)
            assert np.abs(x - y).max() < 1e-5 * np.abs(x).max() + 1e-12, (a, q)
    k = KCSettings(**SMALL)
    s = k.grid
    raw = model.solve((0.0, 0.0, len(s)), (s[0], k.stroke_step, len(s)), test="single right")
    right = _curves(model, raw)
    for q in ("toe", "camber", "force_z"):
        for a, b in (("left", "right"), ("right", "left")):
            x, y = getattr(res.single.wheels[a], q), getattr(right[b], q)
            assert np.abs(x - y).max() <= 1e-5 * np.abs(x).max() + 1e-9, (q, a)


@mbs
def test_sign_conventions(baseline_suite) -> None:
    """The baseline's physics fixes the signs: coil and bushings resist bump; a braking force
    pushes the wheel centre rearward, a traction force forward, a lateral force along +y;
    the pivots 470 mm ahead and 25 mm above the wheel centres give an instant centre ahead
    and above (anti-lift and anti-squat > 0, recession > 0); rolling left side up (phi > 0)
    puts the right wheel in bump; +M_z yields the axle in +z."""
    from twistbeam.suspension.rig import body_roll

    res, _ = baseline_suite
    m = res.metrics
    assert m.wheel_rate_N_per_mm > 19.0  # > the coil alone (25 N/mm x motion ratio^2)
    assert m.braking_compliance_mm_per_kN > 0 and m.traction_compliance_mm_per_kN > 0
    assert res.forces["braking"].wheels["left"].spindle_x[-1] < 0
    assert res.forces["traction"].wheels["left"].spindle_x[-1] > 0
    assert m.lateral_stiffness_N_per_mm > 0
    assert res.forces["lateral_centre"].wheels["right"].wc_y[-1] > 0
    assert m.anti_lift_pct > 0 and m.anti_squat_pct > 0 and m.recession_mm_per_mm > 0
    assert m.side_view_ic_x_mm > 400 and m.side_view_ic_z_mm > 0
    phi = body_roll(res.opposite)
    assert phi[-1] < 0 and res.opposite.stroke[-1] > 0
    assert m.aligning_steer_deg_per_100Nm > 0
    assert -1.0 < m.roll_camber_deg_per_deg < 0  # between rigid axle (-1) and no roll camber
    # the twist beam couples the sides: the held wheel cambers the other way
    assert m.single_other_camber_deg_per_mm * m.single_camber_deg_per_mm < 0
    # the suite's force tests are linear: the curves are straight through the origin
    lat = res.forces["lateral_centre"]
    y = lat.wheels["left"].wc_y
    assert np.abs(y / lat.load - y[-1] / lat.load[-1]).max() < 1e-3 * abs(y[-1] / lat.load[-1])


@mbs
def test_opt_in_responses_equal_the_suite(baseline_suite) -> None:
    from twistbeam.optimise.cases import known_responses
    from twistbeam.suspension.evaluation import evaluate_responses
    from twistbeam.suspension.kc import KCSettings

    res, _ = baseline_suite
    beam = beam_theory_beam()
    plain = evaluate_responses(beam, settings=KCSettings(**SMALL))
    assert plain.braking_steer_deg_per_kN is None
    names = ["braking_steer_deg_per_kN", "roll_steer_deg_per_deg", "wheel_rate_N_per_mm",
             "single_other_toe_deg_per_mm", "aligning_steer_deg_per_100Nm"]
    # the suite ran on the Exudyn model: the opt-in responses on the same solver are the same
    # solves (equal to round-off); chain vs Exudyn is tests/test_chain_solver.py's subject (a
    # force gradient of two solves differs by ~1e-5 relative there, the Newton tolerance 1e-6
    # of each state divided by the small toe change)
    r = evaluate_responses(beam, settings=KCSettings(**SMALL, rig_metrics=names, solver="exudyn"))
    for n in names:
        assert getattr(r, n) == pytest.approx(getattr(res.metrics, n), rel=NEWTON_MBS), n
        assert n in known_responses()
    assert r.roll_stiffness_Nm_per_deg == pytest.approx(plain.roll_stiffness_Nm_per_deg)
    with pytest.raises(ValueError, match="rig_metrics"):
        KCSettings(rig_metrics=["no_such_metric"])


def test_case_with_a_rig_response_asks_for_it() -> None:
    from twistbeam.optimise.cases import CaseStudy

    c = CaseStudy.model_validate({"name": "x", "responses": [
        {"name": "braking_steer_deg_per_kN", "target": 0.0},
        {"name": "roll_stiffness_Nm_per_deg", "target": 400.0}]})
    assert c.kc.rig_metrics == ["braking_steer_deg_per_kN"]
    assert c.kc_overrides == {"rig_metrics": ["braking_steer_deg_per_kN"]}


@mbs
def test_braking_steer_lumped_vs_beam_element_fe() -> None:
    """The cheap check of braking compliance steer against a second solver: the full
    suspension in OpenSees with a corotational beam-element axle (same beam theory as the
    lumped beam; the shell full FE is the `twistbeam validate rig` report). Measured 2.9 %."""
    from twistbeam.design import DESIGN_SPACE
    from twistbeam.reference.fullfe import FullFESettings, FullSuspensionFE
    from twistbeam.suspension.kc import KCSettings
    from twistbeam.suspension.model import SuspensionModel
    from twistbeam.suspension.rig import force_metrics, force_test

    k = KCSettings()
    lumped = force_metrics(force_test(SuspensionModel(baseline_template(), beam_theory_beam()),
                                      "braking", k))
    fe = FullSuspensionFE(DESIGN_SPACE.baseline(), settings=FullFESettings(beam="beam_elements"))
    ref = force_metrics(fe.force_test("braking", k))
    assert abs(ref["braking_steer_deg_per_kN"]) > 5e-3
    assert lumped["braking_steer_deg_per_kN"] == pytest.approx(ref["braking_steer_deg_per_kN"],
                                                               rel=0.05)
    assert lumped["braking_compliance_mm_per_kN"] == pytest.approx(
        ref["braking_compliance_mm_per_kN"], rel=0.02)
    assert math.isfinite(lumped["braking_camber_deg_per_kN"])


@mbs
def test_rig_command_writes_the_report(tmp_path) -> None:
    """`twistbeam rig` with an overlay: every file of the report, the gradient table with
    both columns and the difference, JSON curves that reproduce the table."""
    import importlib
    import json

    from typer.testing import CliRunner

    from twistbeam.cli import COMMAND_MODULES
    from twistbeam.cli.app import app
    from twistbeam.suspension.rig import RIG_METRICS

    for m in COMMAND_MODULES:
        importlib.import_module(m)
    d = baseline_template().model_dump()
    d["name"] = "stiff bushings"
    for side in ("left", "right"):
        d[side]["pivot"]["translational"] = [2 * x for x in d[side]["pivot"]["translational"]]
    template_from_dict(d).save(tmp_path / "stiff.json")
    out = tmp_path / "rig"
    r = CliRunner().invoke(app, ["rig", "--stroke", "10", "--step", "5", "--compare-suspension",
                                 str(tmp_path / "stiff.json"), "-o", str(out)])
    assert r.exit_code == 0, r.output
    for f in ("rig_report.md", "rig_report.html", "rig_report.png", "rig_metrics.csv",
              "rig.json", "rig_parallel_travel.png", "rig_force_tests.png",
              "curves_design_braking.csv", "curves_compare_single_wheel_travel.csv"):
        assert (out / f).stat().st_size > 0, f
    rows = (out / "rig_metrics.csv").read_text().splitlines()
    assert len(rows) == 1 + len(RIG_METRICS) and rows[0].count(",") == 5
    data = json.loads((out / "rig.json").read_text())
    a, b = (data[k]["metrics"] for k in data)
    # stiffer bushings: less lateral compliance, the same wheel rate to 1 %
    assert b["lateral_stiffness_N_per_mm"] > 1.5 * a["lateral_stiffness_N_per_mm"]
    assert b["wheel_rate_N_per_mm"] == pytest.approx(a["wheel_rate_N_per_mm"], rel=0.01)
    html = (out / "rig_report.html").read_text()
    assert "braking_steer_deg_per_kN" in html and "rig_report.png" in html
    r = CliRunner().invoke(app, ["rig", "--stroke", "10", "--step", "3"])
    assert r.exit_code == 2 and "--step = 3 mm" in r.output
    r = CliRunner().invoke(app, ["rig", "--suspension", str(tmp_path / "nope.json")])
    assert r.exit_code == 2 and "not found" in r.output
    r = CliRunner().invoke(app, ["rig", "--solver", "adams", "-o", str(tmp_path / "r2")])
    assert r.exit_code == 2 and "--solver = 'adams'" in r.output
    assert not (tmp_path / "r2").exists()


@mbs
def test_rig_force_check_against_the_shell_fe_coarse() -> None:
    """`twistbeam validate rig`'s comparison on the coarse shell mesh with the beam-theory
    beam (no identification): the braking compliance, set by the bushings, agrees to 2 %; the
    braking steer has the sign and size of the full FE (the -28 % shear-centre coupling of
    docs/suspension.md 10.2 is why no tighter bar applies to this beam)."""
    from twistbeam.design import DESIGN_SPACE
    from twistbeam.reference.rig_check import rig_force_check
    from twistbeam.reference.study import COARSE_MESH

    res = rig_force_check(DESIGN_SPACE.baseline(), mesh=COARSE_MESH, beam="theory",
                          tests=("braking",))
    r = res.rows
    assert r["braking_compliance_mm_per_kN"]["err_pct"] == pytest.approx(0.0, abs=2.0)
    fe, lumped = r["braking_steer_deg_per_kN"]["full_fe"], r["braking_steer_deg_per_kN"]["lumped"]
    assert fe < -0.01 and lumped < -0.005
    assert "braking_steer_deg_per_kN" in res.markdown()


@mbs
def test_rig_takes_the_vehicles_own_beam(tmp_path) -> None:
    """`twistbeam rig --suspension VEHICLE` with no other flag: the beam is the vehicle's own
    (its surrogate when one fits the 1350 mm estate beam, else beam theory on that length),
    never the baseline car's 1200 mm beam."""
    import importlib
    import json
    import shutil
    from pathlib import Path

    from typer.testing import CliRunner

    from twistbeam.cli import COMMAND_MODULES
    from twistbeam.cli.app import app

    for m in COMMAND_MODULES:
        importlib.import_module(m)
    estate = Path("twistbeam/data/vehicles/midsize_estate.json")
    fast = ["--stroke", "10", "--step", "5"]
    r = CliRunner().invoke(app, ["rig", "--suspension", str(estate), *fast,
                                 "-o", str(tmp_path / "a")])
    assert r.exit_code == 0, r.output
    assert "(surrogate)" in r.output  # the estate's sibling surrogate was taken
    # the same file without its surrogate beside it: beam theory on the vehicle's beam
    lone = tmp_path / "estate.json"
    shutil.copy(estate, lone)
    r = CliRunner().invoke(app, ["rig", "--suspension", str(lone), *fast,
                                 "-o", str(tmp_path / "b")])
    assert r.exit_code == 0, r.output
    assert "(theory)" in r.output
    data = json.loads((tmp_path / "b" / "rig.json").read_text())
    assert len(data) == 1
    r = CliRunner().invoke(app, ["rig", "--beam-model", "nonsense", *fast,
                                 "-o", str(tmp_path / "c")])
    assert r.exit_code == 2 and "--beam-model" in r.output


def test_gradient_fit_is_numpys_least_squares() -> None:
    """`slopes` (the closed-form straight-line fit, all rows at once) against numpy's
    least-squares polynomial fit of the same points, row by row, including the fallback to
    the three points nearest zero."""
    from twistbeam.suspension.rig import slope, slopes

    rng = np.random.default_rng(3)
    s = np.linspace(-0.04, 0.04, 21)
    Y = rng.normal(size=(5, 21)) + rng.normal(size=(5, 1)) * s * 1e3
    for half, pick in ((0.01, np.abs(s) <= 0.01 + 1e-12), (1e-4, np.argsort(np.abs(s))[:3])):
        ref = [np.polyfit(s[pick], y[pick], 1)[0] for y in Y]
        # two float paths of a 3..21-point least-squares fit of O(1e3) slopes: round-off
        assert np.allclose(slopes(s, Y, half), ref, rtol=ROUNDOFF, atol=0.0)
        assert slope(s, Y[0], half) == pytest.approx(ref[0], rel=ROUNDOFF)


def test_the_process_model_gives_a_fresh_models_suite() -> None:
    """`run_suite` on a beam uses the thread's model of the vehicle (`model_cache`), moved
    from design to design by `update`; the suite equals a fresh chain model's, curves and
    metrics (every state is solved from the design position, so the iterations are the
    same: round-off at most), also after another design and another vehicle used the cache."""
    from twistbeam.design import DESIGN_SPACE
    from twistbeam.suspension.chain_solver import ChainSuspension
    from twistbeam.suspension.kc import KCSettings
    from twistbeam.suspension.rig import run_suite

    k = KCSettings(stroke_max=0.02, stroke_step=0.005)
    tpl = baseline_template()
    stiff = _scaled_bushings(2.0)
    beams = [beam_theory_beam(DESIGN_SPACE.from_normalised(u))
             for u in ([0.5, -0.5, 0.3, -0.2], [-0.6, 0.4, -0.3, 0.7])]
    cached = [run_suite(b, t, k).to_dict() for b, t in
              ((beams[0], tpl), (beams[1], tpl), (beams[1], stiff), (beams[0], tpl))]
    fresh = [run_suite(ChainSuspension(t, b, contact_drop=k.contact_drop), settings=k).to_dict()
             for b, t in ((beams[0], tpl), (beams[1], tpl), (beams[1], stiff))]
    # abs: metrics and curve points that are zero by the mirror symmetry come out as
    # round-off (~1e-16 of the O(1e-3 .. 1e3) quantities they are computed from) in both
    for got, ref in zip(cached, [*fresh, fresh[0]], strict=True):
        for name, v in ref["metrics"].items():
            assert got["metrics"][name] == pytest.approx(v, rel=SAME_SOLVE, abs=1e-12), name
        for test, cols in ref["curves"].items():
            for col, vals in cols.items():
                if isinstance(vals[0], str):
                    assert got["curves"][test][col] == vals
                else:
                    assert np.allclose(got["curves"][test][col], vals, rtol=SAME_SOLVE,
                                       atol=1e-12), (test, col)
    assert cached[2]["metrics"] != cached[1]["metrics"]  # the stiffer vehicle's own model


def test_each_thread_has_its_own_model() -> None:
    """The model cache is per thread (the web app's request threads each get their own
    model: one model is never solved by two threads at once), and reused within one."""
    import threading

    from twistbeam.suspension.kc import KCSettings
    from twistbeam.suspension.model_cache import cached_model

    tpl, k, beam = baseline_template(), KCSettings(), beam_theory_beam()
    here = cached_model(beam, tpl, k)
    assert cached_model(beam, tpl, k) is here
    other: list[object] = []
    t = threading.Thread(target=lambda: other.append(cached_model(beam, tpl, k)))
    t.start()
    t.join()
    assert other and other[0] is not here

"""The K&C rig suite: every rig test of a twist-beam axle and its gradients (docs/suspension.md
section 10).

Axes ISO 8855 (x forward, y left, z up). Signs as `twistbeam.suspension.kc`: toe + = toe-in,
camber + = top of the wheel outward (both relative to the design position and to the body,
i.e. the rig's ground), stroke + = bump. Body roll phi + = about +x (left side up): the roll of
a left-hand turn, in which the right wheel is in bump, phi = atan((z_R - z_L) / track). Axle
steer = (toe_R - toe_L) / 2, + = the axle yaws about +z (counter-clockwise seen from above).

Tests (the body is the rig's ground; wheel centres are driven vertically, free in x, y and
all rotations; forces ramp linearly and every step is recorded):
- parallel travel: both wheel centres +s;
- opposite travel: left +s, right -s;
- single-wheel travel: left +s, right held at design height;
- lateral force at the contact patch, same and opposite direction (`kc.lateral_force`), and
  a lateral force at the wheel centres, same direction;
- braking: -F_x at both contact patches; traction: +F_x at both wheel centres;
- aligning torque: +M_z on both wheels.

Gradients are least-squares slopes over |s| <= `gradient_range` (default 10 mm) of the
stroke grid; force-test coefficients are secants at the full load (the tests are linear to
far better than the digits given; the curves show it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from twistbeam.lumped.beam import LumpedBeam
from twistbeam.suspension.kc import (
    KCSettings,
    LateralResult,
    StrokeResult,
    WheelCurves,
    _curves,
    lateral_force,
    lateral_paths,
    opposite_stroke,
    parallel_stroke,
    roll_stiffness_free_twist,
    stroke_path,
)
from twistbeam.suspension.model import SIDES, SuspensionModel, WheelLoads
from twistbeam.suspension.model_cache import baseline_vehicle, cached_model
from twistbeam.suspension.rig_metrics import RIG_METRICS, RigMetrics
from twistbeam.suspension.template import SuspensionTemplate

ForceTest = Literal["lateral_centre", "braking", "traction", "aligning"]
FORCE_TESTS: tuple[ForceTest, ...] = ("lateral_centre", "braking", "traction", "aligning")

@dataclass
class ForceResult:
    """A force test: `load` (P,) is the applied force [N] (torque [N m] for 'aligning') per
    wheel at each recorded step, along the test's direction; `wheels` per side."""

    test: ForceTest
    load: np.ndarray
    wheels: dict[str, WheelCurves]

    def table(self) -> dict[str, np.ndarray]:
        unit = "Nm" if self.test == "aligning" else "N"
        cols = {f"load_{unit}": self.load}
        for name, w in self.wheels.items():
            cols[f"{name}_toe_deg"] = np.degrees(w.toe)
            cols[f"{name}_camber_deg"] = np.degrees(w.camber)
            cols[f"{name}_wc_x_mm"] = w.spindle_x * 1e3
            cols[f"{name}_wc_y_mm"] = w.wc_y * 1e3
            cols[f"{name}_force_z_N"] = w.force_z
        return cols


def _force_loads(test: ForceTest, F: float) -> dict[str, WheelLoads]:
    if test == "lateral_centre":
        w = WheelLoads(centre=(0.0, F, 0.0))
    elif test == "braking":
        w = WheelLoads(contact=(-F, 0.0, 0.0))
    elif test == "traction":
        w = WheelLoads(centre=(F, 0.0, 0.0))
    else:
        w = WheelLoads(torque=(0.0, 0.0, F))
    return {name: w for name in SIDES}


def force_test(model: SuspensionModel, test: ForceTest,
               settings: KCSettings | None = None) -> ForceResult:
    """One force test at design height (see the module docstring), recorded at
    `force_points` equal load steps up to the full load."""
    k = settings or KCSettings()
    F = _force_size(test, k)
    P = k.force_points
    raw = model.solve(**force_path(test, k))
    return ForceResult(test=test, load=F * np.arange(1, P + 1) / P, wheels=_curves(model, raw))


def _force_size(test: ForceTest, k: KCSettings) -> float:
    return k.aligning_torque if test == "aligning" else (
        k.lateral_force if test == "lateral_centre" else k.longitudinal_force)


def force_path(test: ForceTest, k: KCSettings) -> dict:
    """The `solve` arguments of a force test."""
    P = k.force_points
    return {"left": (0.0, 0.0, P), "right": (0.0, 0.0, P),
            "loads": _force_loads(test, _force_size(test, k)), "ramp": 1, "test": test}


def single_path(k: KCSettings) -> dict:
    """The `solve` arguments of the single-wheel travel."""
    s = k.grid
    return {"left": (float(s[0]), k.stroke_step, len(s)), "right": (0.0, 0.0, len(s)),
            "ramp": k.ramp_steps, "substeps": k.substeps, "test": "single"}


def test_paths(k: KCSettings) -> dict[str, list[dict]]:
    """The `solve` arguments of each rig test, by the test names of `RIG_METRICS`."""
    return {"parallel": [stroke_path(k, 1.0, "parallel")],
            "opposite": [stroke_path(k, -1.0, "opposite")], "single": [single_path(k)],
            "lateral": list(lateral_paths(k).values()),
            **{t: [force_path(t, k)] for t in FORCE_TESTS}}


def suite_paths(k: KCSettings) -> list[dict]:
    """The `solve` arguments of every test of `run_suite` (for a solver that solves them
    in one batch, `ChainSuspension.prefetch`)."""
    return [p for paths in test_paths(k).values() for p in paths]


def single_wheel_travel(model: SuspensionModel, settings: KCSettings | None = None
                        ) -> StrokeResult:
    """Left wheel centre +s over the stroke grid; the right wheel centre held at design
    height."""
    k = settings or KCSettings()
    raw = model.solve(**single_path(k))
    return StrokeResult(test="single", stroke=k.grid, wheels=_curves(model, raw),
                        track=model.template.track)


# -- metrics ------------------------------------------------------------------------------
def slopes(x: np.ndarray, ys: np.ndarray, half_range: float) -> np.ndarray:
    """Least-squares slopes of each row of ys (..., P) against x (P,) over the points with
    |x| <= half_range (>= 3 points): the straight-line fit's closed form, sum(dx dy) / sum(dx^2)
    about the means, every row at once (a fit per row costs ~0.1 ms in `np.polyfit`)."""
    x = np.asarray(x, float)
    m = np.abs(x) <= half_range * (1 + 1e-9)
    if m.sum() < 3:
        m = np.argsort(np.abs(x))[:3]
    d = x[m] - x[m].mean()
    y = np.asarray(ys, float)[..., m]
    return (y - y.mean(axis=-1, keepdims=True)) @ d / (d @ d)


def slope(x: np.ndarray, y: np.ndarray, half_range: float) -> float:
    """Least-squares slope of y(x) over the points with |x| <= half_range (>= 3 points)."""
    return float(slopes(x, y, half_range))


def wheel_pitch(R: np.ndarray) -> np.ndarray:
    """Rotation of the wheel about the y axis [rad], + = about +y (side view), (P,)."""
    return np.arctan2(R[:, 0, 2], R[:, 2, 2])


# the vehicle data the anti-lift / anti-squat need when the suspension file has none: a
# compact car (docs/suspension.md section 10)
DEFAULT_CG_HEIGHT = 0.55  # [m]
DEFAULT_WHEELBASE = 2.60  # [m]


def vehicle_lh(template: SuspensionTemplate) -> float:
    """wheelbase / centre-of-mass height of the template's vehicle (defaults if absent)."""
    h = template.cg_height if template.cg_height is not None else DEFAULT_CG_HEIGHT
    L = template.wheelbase if template.wheelbase is not None else DEFAULT_WHEELBASE
    return L / h


def parallel_metrics(res: StrokeResult, R: dict[str, np.ndarray], template: SuspensionTemplate,
                     contact_drop: float, half: float) -> dict[str, float]:
    w = res.wheels
    # every fit over the same stroke points at once: (left, right) of each quantity
    rows = [getattr(w[side], q) for q in ("spindle_x", "toe", "camber", "force_z")
            for side in ("left", "right")]
    rows += [wheel_pitch(R["left"]), wheel_pitch(R["right"])]
    dxds, dtoe, dcam, dfz, dbds = (float(v) for v in slopes(res.stroke, np.array(rows), half)
                                   .reshape(5, 2).mean(axis=1))
    # side-view instant centre relative to the wheel centre: v = omega y x r  => (see docs)
    rx, rz = 1.0 / dbds, -dxds / dbds
    wc = np.asarray(template.left.wheel_centre)
    tan_cp = (rz + contact_drop) / rx
    tan_wc = rz / rx
    LH = vehicle_lh(template)
    return {
        "wheel_rate_N_per_mm": dfz * 1e-3,
        "bump_steer_deg_per_mm": math.degrees(dtoe) * 1e-3,
        "bump_camber_deg_per_mm": math.degrees(dcam) * 1e-3,
        "recession_mm_per_mm": -dxds,
        "anti_lift_pct": 100.0 * template.rear_brake_share * tan_cp * LH,
        "anti_squat_pct": 100.0 * tan_wc * LH,
        "side_view_ic_x_mm": (wc[0] + rx) * 1e3,
        "side_view_ic_z_mm": (wc[2] + rz) * 1e3,
    }


def body_roll(res: StrokeResult) -> np.ndarray:
    """Body roll [rad] of an opposite-travel point, + = left side up (left wheel in rebound)."""
    return np.arctan((res.wheels["right"].wc_z - res.wheels["left"].wc_z) / res.track)


def opposite_metrics(res: StrokeResult, R: dict[str, np.ndarray], contact_drop: float,
                     half: float) -> dict[str, float]:
    w = res.wheels
    phi = body_roll(res)
    m = np.abs(res.stroke) <= half * (1 + 1e-9)
    hphi = float(np.abs(phi[m]).max())
    steer = 0.5 * (w["right"].toe - w["left"].toe)
    # phi > 0: the right wheel is the outer one; mirror: outer camber = (c_R(phi) - c_L(phi))/2
    outer = 0.5 * (w["right"].camber - w["left"].camber)
    cy = contact_patch_y_from(R, w, contact_drop)
    dyds = float(slopes(res.stroke, np.array([cy["left"], cy["right"]]), half).mean())
    k_steer, k_camber = slopes(phi, np.array([steer, outer]), hphi)
    return {
        "roll_stiffness_Nm_per_deg": res.roll_stiffness() * math.pi / 180.0,
        "roll_steer_deg_per_deg": float(k_steer),
        "roll_camber_deg_per_deg": float(k_camber),
        "roll_centre_height_mm": res.track / 2 * dyds * 1e3,
    }


def contact_patch_y_from(R: dict[str, np.ndarray], wheels: dict[str, WheelCurves],
                         contact_drop: float) -> dict[str, np.ndarray]:
    """Lateral motion [m] of the point fixed to each wheel `contact_drop` below its centre."""
    d = np.array([0.0, 0.0, -contact_drop])
    return {name: wheels[name].wc_y + (np.einsum("pij,j->pi", R[name], d) - d)[:, 1]
            for name in SIDES}


def lateral_rig_metrics(lat: LateralResult, track: float) -> dict[str, float]:
    """The force-based roll centre (lateral force method) from the same-direction lateral
    test: with the wheel pads holding the wheel centres' height, F_y at both contact patches
    changes the pads' vertical forces by +-dF_z; the axle's moment balance about the point
    where the two force lines cross the centre plane gives its height above the ground,
    h = track/2 (F_z,R - F_z,L) / (2 F_y) (F_z = the pad's force on the wheel, + up)."""
    w = lat.cases["same"]
    df = float(w["right"].force_z[-1] - w["left"].force_z[-1])
    return {"force_roll_centre_height_mm": track / 2 * df / (2 * lat.force) * 1e3}


def single_metrics(res: StrokeResult, half: float) -> dict[str, float]:
    L, Rw = res.wheels["left"], res.wheels["right"]
    k = slopes(res.stroke, np.array([L.force_z, L.toe, L.camber, Rw.toe, Rw.camber,
                                     Rw.force_z]), half)
    return {
        "single_wheel_rate_N_per_mm": float(k[0]) * 1e-3,
        "single_toe_deg_per_mm": math.degrees(k[1]) * 1e-3,
        "single_camber_deg_per_mm": math.degrees(k[2]) * 1e-3,
        "single_other_toe_deg_per_mm": math.degrees(k[3]) * 1e-3,
        "single_other_camber_deg_per_mm": math.degrees(k[4]) * 1e-3,
        "single_other_force_N_per_mm": float(k[5]) * 1e-3,
    }


def force_metrics(r: ForceResult) -> dict[str, float]:
    L, Rw = r.wheels["left"], r.wheels["right"]
    F = float(r.load[-1])
    kn = F / 1e3

    def mean_end(q: str) -> float:
        return 0.5 * (float(getattr(L, q)[-1]) + float(getattr(Rw, q)[-1]))

    if r.test == "lateral_centre":
        return {"lateral_stiffness_N_per_mm": F / mean_end("wc_y") * 1e-3}
    if r.test == "aligning":
        steer = 0.5 * (float(Rw.toe[-1]) - float(L.toe[-1]))
        return {"aligning_steer_deg_per_100Nm": math.degrees(steer) / (F / 100.0)}
    sign = -1.0 if r.test == "braking" else 1.0  # the force's direction along x
    return {
        f"{r.test}_steer_deg_per_kN": math.degrees(mean_end("toe")) / kn,
        f"{r.test}_camber_deg_per_kN": math.degrees(mean_end("camber")) / kn,
        f"{r.test}_compliance_mm_per_kN": sign * mean_end("spindle_x") * 1e3 / kn,
    }


# -- the suite ----------------------------------------------------------------------------
@dataclass
class RigResult:
    """Every rig test of one suspension + beam, and their metrics (SI curves inside)."""

    name: str
    beam_mass_kg: float
    settings: KCSettings
    parallel: StrokeResult
    opposite: StrokeResult
    single: StrokeResult
    lateral: LateralResult
    forces: dict[ForceTest, ForceResult]
    metrics: RigMetrics
    rotations: dict[str, dict[str, np.ndarray]] = field(default_factory=dict, repr=False)

    def to_dict(self) -> dict:
        """JSON-ready: metrics, settings and every curve (units in the column names)."""
        def cols(tab: dict) -> dict:
            return {k: [v if isinstance(v, str) else float(v) for v in vals]
                    for k, vals in tab.items()}

        return {
            "name": self.name, "beam_mass_kg": self.beam_mass_kg,
            "settings": self.settings.model_dump(),
            "metrics": self.metrics.model_dump(),
            "units": {k: m.unit for k, m in RIG_METRICS.items()},
            "curves": {
                "parallel_travel": cols(self.parallel.table()),
                "opposite_travel": cols(self.opposite.table()),
                "single_wheel_travel": cols(self.single.table()),
                "lateral_force_contact_patch": cols(self.lateral.table()),
                **{k: cols(v.table()) for k, v in self.forces.items()},
            },
        }


def _model_for(model_or_beam: SuspensionModel | LumpedBeam,
               template: SuspensionTemplate | None, settings: KCSettings) -> SuspensionModel:
    if not isinstance(model_or_beam, LumpedBeam):
        return model_or_beam
    # this thread's model of the vehicle, moved to the beam (`model_cache`): a new model per
    # call repeated the vehicle's own set-up for every design
    return cached_model(model_or_beam, template or baseline_vehicle(), settings)


def run_suite(model_or_beam: SuspensionModel | LumpedBeam,
              template: SuspensionTemplate | None = None,
              settings: KCSettings | None = None, name: str | None = None) -> RigResult:
    """Run every rig test on a SuspensionModel (or build one for a LumpedBeam in `template`,
    the baseline if None) and compute every metric. Wall time ~50 ms for n = 24 (docs)."""
    k = settings or KCSettings()
    model = _model_for(model_or_beam, template, k)
    prefetch = getattr(model, "prefetch", None)
    if prefetch is not None:
        prefetch(suite_paths(k))
    half = k.gradient_range
    rot: dict[str, dict[str, np.ndarray]] = {}
    par = parallel_stroke(model, k)
    rot["parallel"] = dict(model.last_rotation)
    opp = opposite_stroke(model, k)
    rot["opposite"] = dict(model.last_rotation)
    if k.beam_share:
        opp.roll_stiffness_free_twist = roll_stiffness_free_twist(model, k)
    sgl = single_wheel_travel(model, k)
    rot["single"] = dict(model.last_rotation)
    lat = lateral_force(model, k)
    forces = {}
    for t in FORCE_TESTS:  # each test's rotations: the bushing range check needs them
        forces[t] = force_test(model, t, k)
        rot[t] = dict(model.last_rotation)
    m: dict[str, float] = {}
    m.update(parallel_metrics(par, rot["parallel"], model.template, model.contact_drop, half))
    m.update(opposite_metrics(opp, rot["opposite"], model.contact_drop, half))
    m.update(single_metrics(sgl, half))
    m.update(lat.metrics())
    m.update(lateral_rig_metrics(lat, model.template.track))
    for f in forces.values():
        m.update(force_metrics(f))
    return RigResult(name=name or model.template.name, beam_mass_kg=model.beam.mass,
                     settings=k, parallel=par, opposite=opp, single=sgl, lateral=lat,
                     forces=forces, metrics=RigMetrics(**m), rotations=rot)


def rig_responses(model: SuspensionModel, names: list[str], settings: KCSettings,
                  opposite: StrokeResult | None = None,
                  opposite_rotation: dict[str, np.ndarray] | None = None) -> dict[str, float]:
    """Only the rig metrics in `names`, running only the tests they need (the opposite stroke
    may be passed in when already solved)."""
    tests = {RIG_METRICS[n].test for n in names}
    have = opposite is not None and opposite_rotation is not None
    todo = [p for t, paths in test_paths(settings).items()
            if t in tests and not (t == "opposite" and have) for p in paths]
    prefetch = getattr(model, "prefetch", None)
    if prefetch is not None and todo:  # the tests' states in one Newton batch, not one each
        prefetch(todo)
    half = settings.gradient_range
    m: dict[str, float] = {}
    if "parallel" in tests:
        par = parallel_stroke(model, settings)
        m.update(parallel_metrics(par, dict(model.last_rotation), model.template,
                                  model.contact_drop, half))
    if "opposite" in tests:
        if opposite is None or opposite_rotation is None:
            opposite = opposite_stroke(model, settings)
            opposite_rotation = dict(model.last_rotation)
        m.update(opposite_metrics(opposite, opposite_rotation, model.contact_drop, half))
    if "single" in tests:
        m.update(single_metrics(single_wheel_travel(model, settings), half))
    if "lateral" in tests:
        lat = lateral_force(model, settings)
        m.update(lat.metrics())
        m.update(lateral_rig_metrics(lat, model.template.track))
    for t in FORCE_TESTS:
        if t in tests:
            m.update(force_metrics(force_test(model, t, settings)))
    return {n: m[n] for n in names}

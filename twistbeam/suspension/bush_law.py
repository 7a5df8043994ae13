"""A progressive (nonlinear) pivot bushing from tabulated force-deflection and moment-rotation
curves (a pivot bushing's `progressive` block; docs/suspension.md, "Rig realism").

Per local axis of the pivot bushing (`twistbeam.suspension.template.Bushing`: axial, radial,
radial; torsion, conical, conical) the vehicle file may give a curve: force [N] against
deflection [mm] (`axial`, `radial`: both radial axes) or moment [N m] against rotation [deg]
(`torsion`, `conical`: both conical axes). The tables carry their units in their names,
whatever the file's `units` block says, as the stop and spring tables do
(`twistbeam.suspension.rig_elements`): a supplier's data sheet copied as it is.

A table starts at 0 (0 mm, 0 N) and rises strictly; the bush is symmetric, f(-x) = -f(x), so
the table is mirrored about zero. The curve is monotone cubic (PCHIP) inside the table and
linear with its end slope beyond (`rig_elements.Curve`): force and slope continuous, the slope
> 0 everywhere, so Newton converges. The slope at zero of the mirrored table is the first
segment's, force_N[1] / deflection_mm[1].

The rate and the table: on an axis with a table the bush's force is k T(x) / T'(0) -- the
table scaled so that its slope at zero is the bushing's rate k on that axis (`translational`,
`rotational`). With k equal to the table's first slope (what a consistent file says) that is
the table as it stands; a fit or a tolerance draw that scales k (`twistbeam correlate`,
`twistbeam tolerance`) scales the whole curve, as a harder rubber compound does. The rig warns
when a file's rate and its table's first slope differ (`table_warnings`).

In the chain solver (`twistbeam.suspension.chain_solver`) the linear bushing stays as it is
and `BushElement` adds the difference k (T(x)/T'(0) - x) per axis, on the same deflection
measures: translations in the fixed bushing frame, rotations intrinsic (the rotation vector
of the body's bushing frame relative to the fixed one, the moment in the mid-frame). A linear
table adds zero; a file without a `progressive` block has no element (the same bytes). The
Exudyn reference does not model it and refuses such a vehicle (`exudyn_refusal`)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator
from scipy.spatial.transform import Rotation

from twistbeam.schema import Real
from twistbeam.suspension.rig_elements import (
    FORCE_MAX,
    Curve,
    CurveTable,
    RigElementError,
    check_increasing,
    column,
)

DEFLECTION_MAX_MM = 100.0   # beyond any rubber bush's travel
ROTATION_MAX_DEG = 90.0
MOMENT_MAX_NM = 1e5         # above any road vehicle's bush moment
RATE_MISMATCH = 0.01        # rig warning: rate vs table's first slope differ by > 1 %
_SERIES = 1e-4              # [rad] below: the Taylor series of the SO(3) Jacobians


class BushTableError(RigElementError):
    """A progressive bushing table that breaks a rule (field, value, rule)."""


def _check_table(name: str, c: ForceCurve | MomentCurve) -> None:
    xname, yname = c.X, c.Y
    x, y = getattr(c, xname), getattr(c, yname)
    if len(x) != len(y):
        raise BushTableError(f"{name}.{yname}: {len(y)} values for {len(x)} "
                             f"{xname} values: rule 'one per {xname}'")
    if x[0] != 0.0 or y[0] != 0.0:
        raise BushTableError(f"{name}.{xname}[0], {yname}[0] = {x[0]:g}, {y[0]:g}: rule "
                             "'the table starts at zero: 0, 0 (a symmetric bush: "
                             "f(-x) = -f(x))'")
    for field, v in ((xname, x), (yname, y)):
        check_increasing(f"{name}.{field}", v, BushTableError)
    for field, v, vmax in ((xname, x, c.X_MAX), (yname, y, c.Y_MAX)):
        if v[-1] > vmax:
            raise BushTableError(f"{name}.{field}[{len(v) - 1}] = {v[-1]:g}: rule "
                                 f"'<= {vmax:g}'")
    curve = odd_curve(*c.columns())
    end = float(curve(np.array([curve.x[-1]]))[1][0])
    if not end > 0.0:
        raise BushTableError(f"{name}: slope {end:g} at {xname} = {x[-1]:g}: rule 'the "
                             "monotone cubic's end slope > 0 (it continues the curve beyond "
                             "the table; end the table where the bush still rises)'")


class ForceCurve(CurveTable):
    """A translational axis's force [N] against deflection [mm], from 0 (module docstring)."""

    X: ClassVar[str] = "deflection_mm"
    Y: ClassVar[str] = "force_N"
    X_MAX: ClassVar[float] = DEFLECTION_MAX_MM
    Y_MAX: ClassVar[float] = FORCE_MAX

    deflection_mm: list[Real] = column("deflection [mm], from 0, increasing")
    force_N: list[Real] = column("force [N] at each deflection, from 0")

    def si(self) -> tuple[np.ndarray, np.ndarray]:
        """(deflection [m], force [N])."""
        x, f = self.columns()
        return x * 1e-3, f


class MomentCurve(CurveTable):
    """A rotational axis's moment [N m] against rotation [deg], from 0 (module docstring)."""

    X: ClassVar[str] = "rotation_deg"
    Y: ClassVar[str] = "moment_Nm"
    X_MAX: ClassVar[float] = ROTATION_MAX_DEG
    Y_MAX: ClassVar[float] = MOMENT_MAX_NM

    rotation_deg: list[Real] = column("rotation [deg], from 0, increasing")
    moment_Nm: list[Real] = column("moment [N m] at each rotation, from 0")

    def si(self) -> tuple[np.ndarray, np.ndarray]:
        """(rotation [rad], moment [N m])."""
        x, m = self.columns()
        return np.radians(x), m


AXIS_FIELDS = {"axial": (0,), "radial": (1, 2), "torsion": (0,), "conical": (1, 2)}


class ProgressiveBush(BaseModel):
    """A pivot bushing's progressive curves (module docstring), each optional: `axial`
    (local x), `radial` (local y and z), `torsion` (about local x), `conical` (about y, z).
    At least one."""

    model_config = ConfigDict(extra="forbid")

    axial: ForceCurve | None = Field(None, description="along local x [mm, N]")
    radial: ForceCurve | None = Field(None, description="along local y and z [mm, N]")
    torsion: MomentCurve | None = Field(None, description="about local x [deg, N m]")
    conical: MomentCurve | None = Field(None, description="about local y and z [deg, N m]")

    @model_validator(mode="after")
    def _tables(self) -> ProgressiveBush:
        if all(getattr(self, k) is None for k in AXIS_FIELDS):
            raise BushTableError("progressive = {}: rule 'at least one of axial, radial, "
                                 "torsion, conical'")
        for k in AXIS_FIELDS:
            c = getattr(self, k)
            if c is not None:
                _check_table(f"progressive.{k}", c)
        return self


# -- the law -------------------------------------------------------------------------------
def odd_curve(x: np.ndarray, y: np.ndarray) -> Curve:
    """The curve of a table from zero mirrored about zero (f(-x) = -f(x))."""
    return Curve(np.concatenate([-x[:0:-1], x]), np.concatenate([-y[:0:-1], y]))


def table_curve(c: ForceCurve | MomentCurve) -> Curve:
    """The mirrored curve of a table in SI: N against m, or N m against rad."""
    return odd_curve(*c.si())


def first_slope(c: Curve) -> float:
    """T'(0) [N/m, N m/rad]: the slope at zero (the first segment's, for a mirrored table)."""
    return float(c(np.zeros(1))[1][0])


@dataclass(frozen=True)
class AxisLaws:
    """Three axes' laws in SI: `curves[i]` the table's curve of axis i (None: linear),
    `rates[i]` the bushing's rate k_i. The force of axis i is k_i T_i(x)/T_i'(0)."""

    curves: tuple[Curve | None, Curve | None, Curve | None]
    rates: tuple[float, float, float]
    scales: tuple[float, float, float] = (1.0, 1.0, 1.0)  # k_i / T_i'(0) (`_laws` sets them)

    def force(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(f, df/dx) (..., 3) of the whole law at deflections x (..., 3)."""
        f = x * np.asarray(self.rates)
        df = np.broadcast_to(np.asarray(self.rates), x.shape).copy()
        for i, c in enumerate(self.curves):
            if c is not None:
                s = self.scales[i]
                y, dy = c(x[..., i])
                f[..., i], df[..., i] = s * y, s * dy
        return f, df

    def excess(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(g, dg/dx) (..., 3): the law minus the linear rate, k (T(x)/T'(0) - x) per axis
        (zero on an axis without a table)."""
        g = np.zeros_like(x)
        dg = np.zeros_like(x)
        for i, c in enumerate(self.curves):
            if c is not None:
                k, s = self.rates[i], self.scales[i]
                y, dy = c(x[..., i])
                g[..., i] = s * y - k * x[..., i]
                dg[..., i] = s * dy - k
        return g, dg

    def inverse(self, i: int, f: np.ndarray) -> np.ndarray:
        """The deflection of axis i at force f (bisection on the monotone law; the closed-form
        check of the tests)."""
        f = np.asarray(f, float)
        lo, hi = np.full_like(f, -1.0), np.full_like(f, 1.0)  # [m, rad]: far beyond any bush
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            x = np.zeros((*mid.shape, 3))
            x[..., i] = mid
            above = self.force(x)[0][..., i] > f
            hi, lo = np.where(above, mid, hi), np.where(above, lo, mid)
        return 0.5 * (lo + hi)


def _laws(p: ProgressiveBush, rates: list[float], rotational: bool
          ) -> AxisLaws | None:
    names = ("torsion", "conical") if rotational else ("axial", "radial")
    curves: list[Curve | None] = [None, None, None]
    for name in names:
        c = getattr(p, name)
        if c is not None:
            for i in AXIS_FIELDS[name]:
                curves[i] = table_curve(c)
    if all(c is None for c in curves):
        return None
    k = (float(rates[0]), float(rates[1]), float(rates[2]))
    sc = [1.0 if c is None else k[i] / first_slope(c) for i, c in enumerate(curves)]
    return AxisLaws((curves[0], curves[1], curves[2]), k, (sc[0], sc[1], sc[2]))


def bushing_laws(bush: Any) -> tuple[AxisLaws | None, AxisLaws | None]:
    """(translational, rotational) laws of a template Bushing; None where it has no table."""
    p = getattr(bush, "progressive", None)
    if p is None:
        return None, None
    return _laws(p, bush.translational, False), _laws(p, bush.rotational, True)


def has_progressive(template: Any) -> bool:
    return any(getattr(s.pivot, "progressive", None) is not None
               for s in template.sides.values())


def exudyn_refusal(template: Any) -> str | None:
    """The one-line refusal of a vehicle with a progressive bushing on the Exudyn reference
    (only the chain solver models it); None when it has none."""
    for name, s in template.sides.items():
        p = getattr(s.pivot, "progressive", None)
        if p is not None:
            axes = ", ".join(k for k in AXIS_FIELDS if getattr(p, k) is not None)
            return (f"{name}.pivot.progressive = ({axes}) with --solver exudyn: rule 'a "
                    "progressive bushing needs the chain solver (--solver chain, the "
                    "default)'")
    return None


def table_warnings(template: Any) -> list[str]:
    """One line per pivot axis whose rate and progressive table's first slope differ by more
    than 1 %: the rig scales the table to the rate (module docstring)."""
    out = []
    names = ("axial", "radial-y", "radial-z", "torsion", "conical-y", "conical-z")
    for side, s in template.sides.items():
        tr, rot = bushing_laws(s.pivot)
        for j, law in enumerate((tr, rot)):
            if law is None:
                continue
            unit, f = (("N/mm", 1e-3) if j == 0 else ("N m/deg", math.pi / 180.0))
            for i, c in enumerate(law.curves):
                if c is None:
                    continue
                k0, k = first_slope(c), law.rates[i]
                if abs(k / k0 - 1.0) > RATE_MISMATCH:
                    out.append(f"{side} pivot bushing, {names[3 * j + i]}: rate {k * f:.6g} "
                               f"{unit} differs from its progressive table's first slope "
                               f"{k0 * f:.6g} {unit}: the rig scales the table by "
                               f"{k / k0:.4g} (the rate sets the curve's scale)")
    return out


# -- in the chain solver (`twistbeam.suspension.chain_solver`) ----------------------------
@dataclass(frozen=True)
class BushElement:
    """One side's progressive pivot on its end body: the bushing centre's offset from the
    body's reference point at design `off` [m], the centre `centre` [m], `A` (columns: the
    local axes in vehicle coordinates), the laws (None: linear on those axes)."""

    off: np.ndarray
    centre: np.ndarray
    A: np.ndarray
    trans: AxisLaws | None
    rot: AxisLaws | None


def bush_element(template: Any, name: str, body_ref: np.ndarray) -> BushElement | None:
    """The element of side `name`'s pivot (end body's reference point at design `body_ref`),
    None for a linear bushing."""
    bush = template.sides[name].pivot
    tr, rot = bushing_laws(bush)
    if tr is None and rot is None:
        return None
    c = np.asarray(bush.centre, float)
    return BushElement(c - body_ref, c, np.asarray(bush.frame, float).T, tr, rot)


def _skew(v: np.ndarray) -> np.ndarray:
    out = np.zeros((*v.shape[:-1], 3, 3))
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = v[..., 2], -v[..., 1], v[..., 0]
    return out


def _rotvec(M: np.ndarray) -> np.ndarray:
    return np.asarray(Rotation.from_matrix(M.reshape(-1, 3, 3)).as_rotvec()).reshape(
        M.shape[:-1])


def _expm(v: np.ndarray) -> np.ndarray:
    return np.asarray(Rotation.from_rotvec(v.reshape(-1, 3)).as_matrix()).reshape(
        (*v.shape, 3))


def _deflections(e: BushElement, Xb: np.ndarray, Rb: np.ndarray):
    """(a, u, om): the centre's lever a (S, 3), the translation u in the bushing frame and
    the intrinsic rotation vector om of the body's bushing frame relative to the fixed one."""
    a = np.einsum("sij,j->si", Rb, e.off)
    u = (Xb + a - e.centre) @ e.A
    om = _rotvec(np.einsum("ji,sjk,kl->sil", e.A, Rb, e.A))
    return a, u, om


def bush_wrench(e: BushElement, Xb: np.ndarray, Rb: np.ndarray) -> np.ndarray:
    """The element's wrench (S, 6) on the body (force; moment about its reference point):
    the force -A g(u) at the bushing centre, the moment -A exp(om/2) h(om) (the mid-frame, as
    the linear rotational bushing), g and h the laws' `excess`."""
    a, u, om = _deflections(e, Xb, Rb)
    W = np.zeros((Xb.shape[0], 6))
    if e.trans is not None:
        fp = e.trans.excess(u)[0] @ e.A.T
        W[:, :3] -= fp
        W[:, 3:] -= np.cross(a, fp)
    if e.rot is not None:
        W[:, 3:] -= np.einsum("ij,sjk,sk->si", e.A, _expm(0.5 * om), e.rot.excess(om)[0])
    return W


def _jr(v: np.ndarray) -> np.ndarray:
    """SO(3)'s right Jacobian: exp(v + dv) = exp(v) exp(Jr(v) dv) to first order."""
    t = np.linalg.norm(v, axis=-1)[:, None, None]
    S = _skew(v)
    small = t < _SERIES
    ts = np.where(small, 1.0, t)
    c1 = np.where(small, 0.5, (1.0 - np.cos(ts)) / ts**2)
    c2 = np.where(small, 1.0 / 6.0, (ts - np.sin(ts)) / ts**3)
    return np.eye(3) - c1 * S + c2 * S @ S


def _jl_inv(v: np.ndarray) -> np.ndarray:
    """The inverse of SO(3)'s left Jacobian: log(exp(d) exp(v)) = v + Jl^-1(v) d."""
    t = np.linalg.norm(v, axis=-1)[:, None, None]
    S = _skew(v)
    small = t < _SERIES
    ts = np.where(small, 1.0, t)
    c = np.where(small, 1.0 / 12.0, 1.0 / ts**2 - (1.0 + np.cos(ts)) / (2.0 * ts * np.sin(ts)))
    return np.eye(3) - 0.5 * S + c * S @ S


def bush_tangent(e: BushElement, Xb: np.ndarray, Rb: np.ndarray) -> np.ndarray:
    """d(wrench)/d(body twist) (S, 6, 6) of `bush_wrench` (twist: dx, then dphi with
    R <- exp(dphi) R), exact: the translational part as the chain solver's fixed-frame
    springs with G = A diag(g'(u)) A^T (du = A^T (dx - a x dphi)); the rotational part from
    dom = Jl^-1(om) A^T dphi and d(exp(om/2) h) = exp(om/2) (diag(h') - skew(h) Jr(om/2)/2)
    dom."""
    a, u, om = _deflections(e, Xb, Rb)
    T = np.zeros((Xb.shape[0], 6, 6))
    if e.trans is not None:
        g, dg = e.trans.excess(u)
        G = np.einsum("ij,sj,kj->sik", e.A, dg, e.A)
        fp = g @ e.A.T
        Sa = _skew(a)
        GSa = G @ Sa
        T[:, :3, :3] -= G
        T[:, :3, 3:] += GSa
        T[:, 3:, :3] -= Sa @ G
        T[:, 3:, 3:] += -_skew(fp) @ Sa + Sa @ GSa
    if e.rot is not None:
        h, dh = e.rot.excess(om)
        inner = dh[:, :, None] * np.eye(3) - 0.5 * _skew(h) @ _jr(0.5 * om)
        T[:, 3:, 3:] -= e.A @ _expm(0.5 * om) @ inner @ _jl_inv(om) @ e.A.T
    return T

"""The vehicle file's nonlinear rig elements (docs/suspension.md, "Rig realism"): bump and
rebound stops, a tabulated coil spring, and the linear range of a pivot bushing's rates.

Every block is optional and off by default, so a vehicle file without them gives the linear
rig exactly as before. The tables carry their units in the field names (mm, N, deg), whatever
the file's `units` block says: a force-deflection table is copied from a supplier's data
sheet as it is.

- `StopCurve` (a side's `bump_stop` / `rebound_stop`): a stop coaxial with the coil spring
  (at its arm seat, along its direction: the usual twist-beam layout, a bump stop inside the
  spring). Free for `gap_mm` of travel of the seat along the spring axis (bump: towards the
  body; rebound: away), then the force of the table at the compression beyond the gap.
- `SpringTable` (a coil spring's `table`): spring force [N, compression +] against its length
  [mm]; `design_length_mm` is its length at the design position. The rig uses the table's
  force change from the design position (the rig is relative to the design position, as
  before); the spring's `rate` stays the linear rate of the file, and the element adds the
  table minus that linear rate, so a table of slope `rate` changes nothing.
- `BushingRange` (a pivot bushing's `linear_range`): the deflection up to which the file's
  rates hold (a two-rate bush stiffens beyond it); the rig warns when a test deflects the bush
  beyond it (`twistbeam.suspension.bushing_range`), it does not change the rates.

The curves are monotone cubic (PCHIP) inside the table, so the force and its slope are
continuous for Newton, and linear with the end slope beyond it."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator
from scipy.interpolate import PchipInterpolator

from twistbeam.errors import InputError
from twistbeam.schema import Real

TABLE_MAX_POINTS = 200
FORCE_MAX = 1e6  # [N]: above any road vehicle's stop or spring force


class RigElementError(InputError):
    """A stop, spring table or bushing range that breaks a rule (field, value, rule)."""


def check_increasing(name: str, v: list[float], error: type[RigElementError] = RigElementError
                ) -> None:
    d = np.diff(np.asarray(v, float))
    if np.any(d <= 0):
        k = int(np.argmax(d <= 0)) + 1
        raise error(f"{name}[{k}] = {v[k]:g} after {v[k - 1]:g}: rule 'strictly increasing'")


def column(description: str) -> Any:
    """The Field of a table's column: 2 .. TABLE_MAX_POINTS numbers."""
    return Field(min_length=2, max_length=TABLE_MAX_POINTS, description=description)


class CurveTable(BaseModel):
    """The shape every tabulated curve of the vehicle file shares -- the stops', the spring's
    and the progressive bushing's (`twistbeam.suspension.bush_law`): a column `X` against a
    column `Y`, each declared with `column` (2 .. TABLE_MAX_POINTS numbers), units in their
    names, no other keys than the subclass's. Each subclass states its own rules (their
    messages name its fields)."""

    model_config = ConfigDict(extra="forbid")

    X: ClassVar[str]
    Y: ClassVar[str]

    def columns(self) -> tuple[np.ndarray, np.ndarray]:
        """(X, Y) as float arrays, in the table's own units."""
        return (np.asarray(getattr(self, self.X), float),
                np.asarray(getattr(self, self.Y), float))


class StopCurve(CurveTable):
    """A bump or rebound stop (module docstring): free gap, then force vs compression."""

    X: ClassVar[str] = "compression_mm"
    Y: ClassVar[str] = "force_N"

    gap_mm: Real = Field(ge=0.0, le=300.0, description="free travel before contact [mm]")
    compression_mm: list[Real] = column("compression beyond contact [mm], from 0")
    force_N: list[Real] = column("stop force [N] at each compression, from 0")

    @model_validator(mode="after")
    def _table(self) -> StopCurve:
        if len(self.compression_mm) != len(self.force_N):
            raise RigElementError(f"force_N: {len(self.force_N)} values for "
                                  f"{len(self.compression_mm)} compressions: rule 'one force "
                                  "per compression'")
        if self.compression_mm[0] != 0.0 or self.force_N[0] != 0.0:
            raise RigElementError(f"compression_mm[0], force_N[0] = {self.compression_mm[0]:g}"
                                  f", {self.force_N[0]:g}: rule 'the table starts at contact: "
                                  "0 mm, 0 N'")
        check_increasing("compression_mm", self.compression_mm)
        check_increasing("force_N", self.force_N)  # a stop only stiffens: monotone force
        if self.force_N[-1] > FORCE_MAX:
            raise RigElementError(f"force_N = {self.force_N[-1]:g}: rule '<= {FORCE_MAX:g} N'")
        return self


class SpringTable(CurveTable):
    """A coil spring's force against its length (module docstring)."""

    X: ClassVar[str] = "length_mm"
    Y: ClassVar[str] = "force_N"

    length_mm: list[Real] = column("spring length [mm], increasing")
    force_N: list[Real] = column("spring force [N] (compression +) at each length")
    design_length_mm: Real = Field(gt=0.0, le=2000.0,
                                   description="its length at the design position [mm]")

    @model_validator(mode="after")
    def _table(self) -> SpringTable:
        if len(self.length_mm) != len(self.force_N):
            raise RigElementError(f"force_N: {len(self.force_N)} values for "
                                  f"{len(self.length_mm)} lengths: rule 'one force per "
                                  "length'")
        check_increasing("length_mm", self.length_mm)
        # a longer spring pushes less: force strictly decreasing with length
        check_increasing("force_N (from the longest length)", self.force_N[::-1])
        if not self.length_mm[0] <= self.design_length_mm <= self.length_mm[-1]:
            raise RigElementError(f"design_length_mm = {self.design_length_mm:g}: rule "
                                  f"'inside the table, {self.length_mm[0]:g} .. "
                                  f"{self.length_mm[-1]:g} mm'")
        return self


class BushingRange(BaseModel):
    """The deflections up to which a pivot bushing's rates hold (local axes: axial, radial,
    radial; torsion, conical, conical)."""

    model_config = ConfigDict(extra="forbid")

    translational_mm: list[Real] = Field(min_length=3, max_length=3,
                                         description="[mm] per local axis")
    rotational_deg: list[Real] = Field(min_length=3, max_length=3,
                                       description="[deg] per local axis")

    @model_validator(mode="after")
    def _positive(self) -> BushingRange:
        for name in ("translational_mm", "rotational_deg"):
            v = getattr(self, name)
            if not all(x > 0 for x in v):
                raise RigElementError(f"linear_range.{name} = {v}: rule 'every limit > 0'")
        return self


class CurbLoad(BaseModel):
    """The vehicle at curb on the rig (`twistbeam.suspension.curb`): the rig first finds the
    wheel-centre height at which the springs carry this load (a static solve with the
    spring's absolute force), then runs every test from there. The unsprung weight acts at
    the wheel centre, where the wheel pad pushes: the pad carries (corner - unsprung) g."""

    model_config = ConfigDict(extra="forbid")

    corner_mass_kg: Real = Field(gt=0.0, le=2000.0, description="mass on each rear wheel's "
                                 "scale at curb [kg]")
    unsprung_mass_kg: Real | None = Field(None, ge=0.0, le=500.0, description="per side "
                                          "[kg]; default: the side's arm_mass")
    spring_force_design_N: Real | None = Field(
        None, ge=0.0, le=FORCE_MAX, description="the coil spring's force at the design "
        "position [N] (a spring without a table); a spring table gives its own")


# -- the force laws ------------------------------------------------------------------------
class Curve:
    """y(x) monotone cubic inside the table, linear with the end slopes outside, SI."""

    def __init__(self, x: np.ndarray, y: np.ndarray) -> None:
        self.x, self.y = np.asarray(x, float), np.asarray(y, float)
        self._p = PchipInterpolator(self.x, self.y, extrapolate=False)
        self._dp = self._p.derivative()

    def __call__(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(y, dy/dx) at x."""
        x0, x1 = self.x[0], self.x[-1]
        xc = np.clip(x, x0, x1)
        y, d = self._p(xc), self._dp(xc)
        d0, d1 = float(self._dp(x0)), float(self._dp(x1))
        y = np.where(x < x0, self.y[0] + d0 * (x - x0), np.where(x > x1, self.y[-1]
                                                                 + d1 * (x - x1), y))
        d = np.where(x < x0, d0, np.where(x > x1, d1, d))
        return y, d


@dataclass(frozen=True)
class AxialLaw:
    """g(delta) [N] of an element along the spring axis, delta [m] the seat's travel along the
    axis from the design position (+ towards the body: bump); the force on the arm is
    -g d. Sum of: the spring table minus its linear rate, a bump stop, a rebound stop."""

    rate: float
    spring: Curve | None = None        # force [N] vs compression [m] from the design length
    preload: float = 0.0               # [N] the spring's force at design (curb only)
    bump: tuple[float, Curve] | None = None      # (gap [m], force vs compression [m])
    rebound: tuple[float, Curve] | None = None

    def __call__(self, delta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        g = np.full_like(delta, self.preload)
        dg = np.zeros_like(delta)
        if self.spring is not None:
            f, df = self.spring(delta)
            f0, _ = self.spring(np.zeros(1))
            g += f - f0[0] - self.rate * delta
            dg += df - self.rate
        if self.bump is not None:
            gap, c = self.bump
            on = delta > gap
            f, df = c(np.where(on, delta - gap, 0.0))
            g += np.where(on, f, 0.0)
            dg += np.where(on, df, 0.0)
        if self.rebound is not None:
            gap, c = self.rebound
            on = -delta > gap
            f, df = c(np.where(on, -delta - gap, 0.0))
            g -= np.where(on, f, 0.0)
            dg += np.where(on, df, 0.0)
        return g, dg


def stop_curve(s: StopCurve) -> tuple[float, Curve]:
    x, f = s.columns()
    return s.gap_mm * 1e-3, Curve(x * 1e-3, f)


def spring_curve(t: SpringTable) -> Curve:
    """Force [N] against compression [m] from the design length (compression = L_d - L)."""
    length, f = t.columns()
    return Curve((t.design_length_mm - length)[::-1] * 1e-3, f[::-1])


def axial_law(side, curb: CurbLoad | None = None) -> AxialLaw | None:
    """The nonlinear axial element of a template side, None when it has none; with `curb`,
    the spring's absolute force at design is included (its preload)."""
    spr = side.spring
    table = getattr(spr, "table", None)
    bump, reb = getattr(side, "bump_stop", None), getattr(side, "rebound_stop", None)
    if table is None and bump is None and reb is None and curb is None:
        return None
    preload = 0.0
    if curb is not None:
        if table is not None:
            preload = float(spring_curve(table)(np.zeros(1))[0][0])
        elif curb.spring_force_design_N is not None:
            preload = float(curb.spring_force_design_N)
        else:
            raise RigElementError("curb.spring_force_design_N: missing: rule 'a curb load "
                                  "needs the spring's force: a spring table or "
                                  "spring_force_design_N'")
    return AxialLaw(rate=float(spr.rate), spring=spring_curve(table) if table else None,
                    preload=preload, bump=stop_curve(bump) if bump else None,
                    rebound=stop_curve(reb) if reb else None)


# -- in the chain solver (`twistbeam.suspension.chain_solver`) ----------------------------
@dataclass(frozen=True)
class AxialElement:
    """One side's axial element on its end body: the seat's offset from the body's reference
    point at design `off` [m], the seat at design `point` [m], the axis `d` (unit), the law."""

    off: np.ndarray
    point: np.ndarray
    d: np.ndarray
    law: AxialLaw


def axial_element(template, name: str, body_ref: np.ndarray) -> AxialElement | None:
    """The element of side `name` of a template whose end body's reference point at design
    is `body_ref`."""
    side = template.sides[name]
    law = axial_law(side, getattr(template, "curb", None))
    if law is None:
        return None
    seat = np.asarray(side.spring.seat, float)
    d = np.asarray(side.spring.direction, float)
    return AxialElement(seat - body_ref, seat, d / np.linalg.norm(d), law)


def _rotate(R: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.einsum("...ij,...j->...i", R, v)


def axial_wrench(e: AxialElement, Xb: np.ndarray, Rb: np.ndarray) -> np.ndarray:
    """The element's wrench (..., 6) on the body (force; moment about the reference point):
    the force on the arm is -g(delta) d at the seat, delta = d . (seat - seat at design)."""
    a = _rotate(Rb, np.broadcast_to(e.off, Xb.shape))
    delta = (Xb + a - e.point) @ e.d
    g, _ = e.law(delta)
    fp = g[..., None] * e.d
    return np.concatenate([-fp, -np.cross(a, fp)], axis=-1)


def _skew(v: np.ndarray) -> np.ndarray:
    out = np.zeros((*v.shape[:-1], 3, 3))
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = v[..., 2], -v[..., 1], v[..., 0]
    return out


def axial_tangent(e: AxialElement, Xb: np.ndarray, Rb: np.ndarray) -> np.ndarray:
    """d(wrench)/d(body twist) (S, 6, 6) of `axial_wrench`: the fixed-direction spring's
    tangent of the chain solver with the local rate g'(delta) (dp = dx - a x dphi)."""
    a = _rotate(Rb, np.broadcast_to(e.off, Xb.shape))
    delta = (Xb + a - e.point) @ e.d
    g, dg = e.law(delta)
    G = dg[:, None, None] * np.outer(e.d, e.d)
    fp = g[:, None] * e.d
    Sa = _skew(a)
    GSa = G @ Sa
    T = np.zeros((Xb.shape[0], 6, 6))
    T[:, :3, :3] -= G
    T[:, :3, 3:] += GSa
    T[:, 3:, :3] -= Sa @ G
    T[:, 3:, 3:] += -_skew(fp) @ Sa + Sa @ GSa
    return T

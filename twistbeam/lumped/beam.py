"""LumpedBeam: the paper's lumped-compliance linkage model of the torsion beam (section 3.2).

n rigid links along the beam, each with its mass, mass centre and inertia tensor; n - 1
hinges (ball joints) between them, each carrying a nonlinear twist spring about y and two
linear bending springs about x (vertical bending) and z (fore-aft bending).

Coordinates: the beam frame of `twistbeam.mesh` (x forward, y along the beam, z up; origin on
the virtual-apex line at mid-length). Link 0 is at the lowest y (the right end, y = -L/2),
link n-1 at the highest (left end). Hinge i joins link i and link i+1.
All values SI: kg, m, kg m^2, rad, N m, N m/rad. This module knows nothing of FE or vehicles.
"""

from __future__ import annotations

from functools import cached_property
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator
from scipy.interpolate import PchipInterpolator

from twistbeam.errors import InputError
from twistbeam.io import atomic_write_text, format_validation_error, load_structured
from twistbeam.lumped.provenance import Provenance
from twistbeam.lumped.stress import BeamStress
from twistbeam.schema import Int, Real

SCHEMA_VERSION = 1
SI_UNITS = "SI: m, kg, kg m^2, rad, N m, N m/rad; beam frame x fwd, y along, z up"
HINGE_OFFSET_MAX = 0.5  # [m] largest x or z distance of a hinge point from its links' centres

Vec3 = Annotated[list[Real], Field(min_length=3, max_length=3)]


class TwistSpring(BaseModel):
    """Moment-angle curve of a hinge's twist (y) spring, odd-symmetric in the angle.

    kind 'eq1': the paper's Equation 1 for x = |theta| >= 0,
        f = k x                                                   for x < c1
        f = (c2 - x)/(c2 - c1) k x + (x - c1)/(c2 - c1) a x^b     for c1 <= x < c2
        f = a x^b                                                 for x >= c2
      and M(theta) = sign(theta) f(|theta|).
      Units: k [N m/rad], a [N m/rad^b], b [-], c1, c2 [rad].
    kind 'table': angles [rad] (increasing, first 0) and moments [N m] (first 0); a
      monotone piecewise-cubic (PCHIP) curve through them, extended linearly with the end
      slope beyond the last angle.
    """

    model_config = ConfigDict(extra="forbid")

    kind: Literal["eq1", "table"]
    k: Real | None = Field(None, description="initial stiffness [N m/rad]")
    a: Real | None = Field(None, description="power-law coefficient [N m/rad^b]")
    b: Real | None = Field(None, description="power-law exponent [-]")
    c1: Real | None = Field(None, description="end of the linear range [rad]")
    c2: Real | None = Field(None, description="start of the power-law range [rad]")
    angles: list[Real] | None = Field(None, description="table angles [rad]")
    moments: list[Real] | None = Field(None, description="table moments [N m]")

    @model_validator(mode="after")
    def _check(self) -> TwistSpring:
        if self.kind == "eq1":
            for name in ("k", "a", "b", "c1", "c2"):
                if getattr(self, name) is None:
                    raise InputError(f"twist spring eq1: {name} missing: rule 'eq1 needs k, a, b, "
                                     "c1, c2'")
            k, a, _, c1, c2 = self.eq1_parameters
            if not k > 0:
                raise InputError(f"twist spring: k = {self.k}: rule 'k > 0'")
            if not a > 0:
                raise InputError(f"twist spring: a = {self.a}: rule 'a > 0'")
            if not 0 < c1 < c2:
                raise InputError(f"twist spring: c1 = {self.c1}, c2 = {self.c2}: rule "
                                 "'0 < c1 < c2'")
        else:
            if self.angles is None or self.moments is None:
                raise InputError("twist spring table: rule 'table needs angles and moments'")
            x = np.asarray(self.angles)
            if len(x) != len(self.moments) or len(x) < 3:
                raise InputError("twist spring table: rule 'angles and moments of equal length "
                                 ">= 3'")
            if x[0] != 0.0 or self.moments[0] != 0.0 or np.any(np.diff(x) <= 0):
                raise InputError("twist spring table: rule 'angles increase from 0, moment(0)=0'")
        return self

    # -- evaluation --------------------------------------------------------------------------
    @property
    def eq1_parameters(self) -> tuple[float, float, float, float, float]:
        """(k, a, b, c1, c2) of an 'eq1' spring (units as the fields)."""
        k, a, b, c1, c2 = self.k, self.a, self.b, self.c1, self.c2
        if k is None or a is None or b is None or c1 is None or c2 is None:
            raise InputError(f"twist spring of kind {self.kind!r} has no Eq. 1 parameters")
        return k, a, b, c1, c2

    @property
    def table(self) -> tuple[np.ndarray, np.ndarray]:
        """(angles [rad], moments [N m]) of a 'table' spring."""
        if self.angles is None or self.moments is None:
            raise InputError(f"twist spring of kind {self.kind!r} has no table")
        return np.asarray(self.angles, dtype=float), np.asarray(self.moments, dtype=float)

    def moment(self, theta: float | np.ndarray) -> np.ndarray:
        """Spring moment [N m] at hinge angle theta [rad] (odd in theta)."""
        th = np.asarray(theta, dtype=float)
        return np.sign(th) * self._f(np.abs(th))

    def stiffness(self, theta: float | np.ndarray) -> np.ndarray:
        """Tangent stiffness dM/dtheta [N m/rad] (even in theta)."""
        th = np.abs(np.asarray(theta, dtype=float))
        if self.kind == "table":
            # beyond the table the curve continues with its end slope
            return self._pchip().derivative()(np.minimum(th, self.table[0][-1]))
        k, a, b, c1, c2 = self.eq1_parameters
        x = np.maximum(th, 1e-300)
        lin = np.full_like(x, k)
        pw = a * b * x ** (b - 1.0)
        w = (x - c1) / (c2 - c1)
        blend = (1 - w) * k + w * pw + (a * x**b - k * x) / (c2 - c1)
        return np.where(x < c1, lin, np.where(x < c2, blend, pw))

    def _f(self, x: np.ndarray) -> np.ndarray:
        if self.kind == "table":
            x_end, m_end, slope_end = self._table_end
            inside = self._pchip()(np.minimum(x, x_end))
            return np.where(x <= x_end, inside, m_end + slope_end * (x - x_end))
        k, a, b, c1, c2 = self.eq1_parameters
        w = (x - c1) / (c2 - c1)
        power = a * np.power(x, b)
        return np.where(x < c1, k * x, np.where(x < c2, (1 - w) * k * x + w * power, power))

    def _pchip(self) -> PchipInterpolator:
        return self._interp

    @cached_property
    def _table_end(self) -> tuple[float, float, float]:
        # the table's last angle [rad], moment [N m] and end slope [N m/rad], once (the
        # slope differentiates the interpolant: a new spline per call otherwise)
        xa, ma = self.table
        return float(xa[-1]), float(ma[-1]), float(self._pchip().derivative()(xa[-1]))

    @cached_property
    def _interp(self) -> PchipInterpolator:
        # built once: a fatigue evaluation calls moment() per state (a cached property is
        # not a field: equality and JSON are unchanged)
        return PchipInterpolator(*self.table)

    @property
    def initial_stiffness(self) -> float:
        """dM/dtheta at theta = 0 [N m/rad]."""
        return float(self.stiffness(0.0))


def _short(v: list[float]) -> str:
    return "[" + ", ".join(f"{x:.4g}" for x in v[:4]) + (", ...]" if len(v) > 4 else "]")


class Link(BaseModel):
    """One rigid link. mass [kg]; com [m]; inertia about com [kg m^2]; y span [m]."""

    model_config = ConfigDict(extra="forbid")


    mass: Real = Field(gt=0, le=1e4, description="[kg]")
    com: Vec3 = Field(description="mass centre (x, y, z) [m], beam frame")
    inertia: Annotated[list[float], Field(min_length=6, max_length=6)] = Field(
        description="(Ixx, Iyy, Izz, Ixy, Iyz, Ixz) about the mass centre [kg m^2]; "
        "Ixy = int x y dm (tensor convention: off-diagonal entries of the tensor are -Ixy ...)"
    )
    y_start: Real = Field(ge=-5.0, le=5.0, description="[m]")
    y_end: Real = Field(ge=-5.0, le=5.0, description="[m]")

    def inertia_tensor(self) -> np.ndarray:
        """3x3 inertia tensor about the mass centre [kg m^2]."""
        Ixx, Iyy, Izz, Ixy, Iyz, Ixz = self.inertia
        return np.array([[Ixx, -Ixy, -Ixz], [-Ixy, Iyy, -Iyz], [-Ixz, -Iyz, Izz]])


class Hinge(BaseModel):
    """Ball joint between link i and i+1 with its springs."""

    model_config = ConfigDict(extra="forbid")

    point: Vec3 = Field(description="hinge location (x, y, z) [m], beam frame")
    kx: Real = Field(gt=0, le=1e12,
                     description="bending spring about x (vertical bending) [N m/rad]")
    kz: Real = Field(gt=0, le=1e12,
                     description="bending spring about z (fore-aft bending) [N m/rad]")
    twist: TwistSpring = Field(description="nonlinear spring about y (twist)")
    twist_alternative: TwistSpring | None = Field(
        None, description="the other identified form of the same twist spring (eq1 when twist "
        "is a table and vice versa); not used by the models, kept for comparison/surrogates")
    translational: Vec3 | None = Field(
        None, description="translational springs of the hinge along its frame's x (shear), "
        "y (axial), z (shear) [N/m]; None: a rigid ball joint (the paper's model)")
    twist_bending: Annotated[list[float], Field(min_length=2, max_length=2)] = Field(
        default_factory=lambda: [0.0, 0.0],
        description="bending-twist (Wagner) coupling (c_x, c_z) [N m/rad^2]: the bending "
        "moments get c_x theta_y^2 and c_z theta_y^2, the twist moment 2 theta_y (c_x theta_x "
        "+ c_z theta_z) (`twistbeam.lumped.wagner`); zeros: independent springs (the paper)")

    @model_validator(mode="after")
    def _check_translational(self) -> Hinge:
        if self.translational is not None and not all(v > 0 for v in self.translational):
            raise InputError(f"hinge translational = {self.translational}: rule 'all > 0 N/m'")
        return self


class LumpedBeam(BaseModel):
    """The lumped-compliance linkage model of one beam design (JSON-serialisable)."""

    model_config = ConfigDict(extra="forbid")

    schema_version: int = SCHEMA_VERSION
    units: str = SI_UNITS
    n: Int = Field(ge=2, le=200)
    length: Real = Field(gt=0, le=3.0, description="beam length [m]")
    hinge_placement: Literal["centroid", "shear_centre"] = "shear_centre"
    links: list[Link]
    hinges: list[Hinge]
    provenance: Provenance = Field(description="what produced it: model, design, settings "
                                   "and code version")
    stress: BeamStress | None = Field(
        None, description="per-hinge surface stress from the hinge state "
        "(`twistbeam.lumped.stress`); None: not identified (older files, surrogate beams)")

    @model_validator(mode="after")
    def _check(self) -> LumpedBeam:
        if self.schema_version > SCHEMA_VERSION:
            raise InputError(f"schema_version = {self.schema_version}: rule 'schema_version <= "
                             f"{SCHEMA_VERSION}' (file written by a newer twistbeam)")
        if len(self.links) != self.n:
            raise InputError(f"links: {len(self.links)} given: rule 'exactly n = {self.n} links'")
        if len(self.hinges) != self.n - 1:
            raise InputError(f"hinges: {len(self.hinges)} given: rule 'exactly n - 1 = "
                             f"{self.n - 1} hinges'")
        if self.stress is not None and self.stress.n_hinges != self.n - 1:
            raise InputError(f"stress: {self.stress.n_hinges} hinges: rule 'exactly n - 1 = "
                             f"{self.n - 1} hinges'")
        return self

    def physical_problem(self) -> str | None:
        """The first physical inconsistency of a beam read from a file, or None: units not SI,
        a twist table whose moment does not increase with the angle, an inertia tensor that
        is not one, links that do not tile the beam length in order, a hinge not where its two
        links meet or off the beam. Checked by `load` (code may build stand-ins freely)."""
        if self.units != SI_UNITS:
            return f"units = {self.units!r}: rule 'the file is in SI ({SI_UNITS})'"
        for i, h in enumerate(self.hinges):
            for name, t in (("twist", h.twist), ("twist_alternative", h.twist_alternative)):
                if t is not None and t.kind == "table" and t.moments is not None and (
                        not np.all(np.isfinite(t.moments)) or np.any(np.diff(t.moments) <= 0)):
                    return (f"hinges.{i}.{name}: moments {_short(t.moments)}: rule 'moments "
                            "increase with the angle (a positive stiffness)'")
        for i, link in enumerate(self.links):
            if not link.y_start < link.y_end:
                return (f"links.{i}: y_start = {link.y_start:g} m, y_end = {link.y_end:g} m: "
                        "rule 'y_start < y_end'")
            if not link.y_start - 1e-9 <= link.com[1] <= link.y_end + 1e-9:
                return (f"links.{i}.com y = {link.com[1]:g} m: rule 'inside the link's span "
                        f"{link.y_start:g} .. {link.y_end:g} m'")
            ev = np.linalg.eigvalsh(link.inertia_tensor())
            if np.any(ev <= 0) or ev[0] + ev[1] < ev[2] * (1 - 1e-6):
                return (f"links.{i}: inertia = {_short(link.inertia)}: rule 'a physical inertia "
                        "tensor (principal moments > 0, each <= the sum of the other two)'")
        return self._geometry_problem()

    def _geometry_problem(self) -> str | None:
        """Links tile a span of the beam's length in order (-L/2 .. L/2 for a whole beam);
        hinge i sits between links i and i+1."""
        tol = 1e-6 * self.length
        span = self.links[-1].y_end - self.links[0].y_start
        if abs(span - self.length) > tol:
            return (f"links span {self.links[0].y_start:g} .. {self.links[-1].y_end:g} "
                    f"m: rule 'the links cover the beam length {self.length:g} m'")
        for i, h in enumerate(self.hinges):
            a, b = self.links[i], self.links[i + 1]
            if abs(a.y_end - b.y_start) > tol:
                return (f"links[{i}].y_end = {a.y_end:g} m, links[{i + 1}].y_start = "
                        f"{b.y_start:g} m: rule 'consecutive links meet'")
            if abs(h.point[1] - a.y_end) > tol:
                return (f"hinges[{i}].point y = {h.point[1]:g} m: rule 'the hinge sits "
                        f"where links {i} and {i + 1} meet, y = {a.y_end:g} m'")
            for j, axis in ((0, "x"), (2, "z")):
                centre = 0.5 * (a.com[j] + b.com[j])
                if abs(h.point[j] - centre) > HINGE_OFFSET_MAX:
                    return (f"hinges[{i}].point {axis} = {h.point[j]:g} m: rule 'on "
                            f"the beam: within {HINGE_OFFSET_MAX:g} m of the links' "
                            f"mass centres ({axis} = {centre:g} m)'")
        return None

    def identified_twist_range(self) -> float | None:
        """End-to-end twist [rad] the twist tables span (sum over hinges of the last table
        angle; the beam's springs are known up to there), None if no hinge has a table."""
        total = 0.0
        for h in self.hinges:
            tab = next((t for t in (h.twist, h.twist_alternative)
                        if t is not None and t.kind == "table"), None)
            if tab is None or tab.angles is None:
                return None
            total += float(tab.angles[-1])
        return total

    @property
    def mass(self) -> float:
        """Total mass [kg] (the paper's f1)."""
        return float(sum(link.mass for link in self.links))

    def save(self, path: str | Path) -> None:
        """Write JSON atomically."""
        atomic_write_text(path, self.model_dump_json(indent=2) + "\n")

    @classmethod
    def load(cls, path: str | Path) -> LumpedBeam:
        """Read and validate a LumpedBeam JSON file; a bad file is an `InputError` naming the
        file, the field, the value and the rule."""
        raw = load_structured(path, "LumpedBeam file", suffixes=(".json",))
        try:  # strict: in a file a number is a number, never a string or a boolean
            beam = cls.model_validate(raw, strict=True)
        except ValidationError as e:
            raise InputError(format_validation_error(
                f"LumpedBeam file {path}: invalid", e)) from None
        problem = beam.physical_problem()
        if problem is not None:
            raise InputError(f"LumpedBeam file {path}: invalid\n  {problem}")
        return beam

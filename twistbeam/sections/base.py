"""What every section family is: typed parameters, a design box, manufacturing rules, a
midline, section properties, and a mesh of its midline surface.

A family's parameters are a strict pydantic model (numbers are numbers, unknown fields are
refused, units in the names: ``_mm``, ``_deg``). Building a `FamilySection` checks them and
the family's manufacturing rules; the first broken one is a `FamilyError` naming the field,
the value and the rule (CLI exit status 2), before any computation. The design box
(`bounds`) is separate: a section outside it is valid, only not in the box an optimiser or a
surrogate covers.

The manufacturing rules are stated with their reasons in `twistbeam.sections.rules`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, ClassVar

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from twistbeam.design import MM, BeamTemplate
from twistbeam.errors import InputError
from twistbeam.materials import MaterialData, material
from twistbeam.section import Material, SectionProperties
from twistbeam.sections.geometry import MidPath
from twistbeam.sections.properties import open_wall_J, path_properties


class FamilyError(InputError):
    """A family, its parameters or a manufacturing rule broken (field, value, rule)."""


class FamilyParams(BaseModel):
    """Base of the families' parameter models (strict, frozen, no unknown fields)."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)

    T_mm: float = Field(gt=0.0, allow_inf_nan=False)  # wall thickness [mm], every family

    # design box of each parameter [its own unit] (docs/families.md)
    BOUNDS: ClassVar[dict[str, tuple[float, float]]] = {}
    # parameters a family's surrogate holds fixed (the others span BOUNDS)
    SURROGATE_FIXED: ClassVar[dict[str, float]] = {}
    # the family's further surrogates, by name: (box of the variables each spans, the values
    # it holds fixed); the family's own surrogate (its name) spans BOUNDS less SURROGATE_FIXED
    SURROGATE_VARIANTS: ClassVar[dict[str, tuple[dict[str, tuple[float, float]],
                                                 dict[str, float]]]] = {}
    # (bend_force [N], bend_moment [N m]) of the family campaign's four bending tests; None:
    # the FE defaults (`FESettings`: the V's 3000 N, 1500 N m)
    CAMPAIGN_BEND_LOADS: ClassVar[tuple[float, float] | None] = None

    def surrogate_name(self, family: str) -> str:
        """The name of the surrogate that covers these parameters (the family's own unless a
        family says otherwise, e.g. the U's hat)."""
        return family


@dataclass(frozen=True)
class WallGeometry:
    """area [m^2], centroid (x, z) [m], central Ix = int z^2 dA, Iz = int x^2 dA,
    Ixz = int x z dA [m^4] (the `twistbeam.section` convention)."""

    area: float
    centroid: tuple[float, float]
    Ix: float
    Iz: float
    Ixz: float


def section_material(m: MaterialData) -> Material:
    """The shell / beam models' elastic material (E, nu, density) of a library material."""
    return Material(E=m.E, nu=m.nu, rho=m.density)


@dataclass(frozen=True)
class FamilySection(ABC):
    """A section of one family: parameters, material (library name), beam template.

    Subclasses set `family` (its name), `Params` (its parameter model) and implement `path`
    (the mid-section's midline) and `check_rules`.
    """

    params: FamilyParams
    material_name: str = "S355"
    template: BeamTemplate = field(default_factory=BeamTemplate)

    family: ClassVar[str] = ""
    Params: ClassVar[type[FamilyParams]] = FamilyParams
    description: ClassVar[str] = ""

    def __post_init__(self) -> None:
        _ = self.material_data  # an unknown material is refused here (MaterialError)
        self.check_rules()

    # -- inputs ----------------------------------------------------------------------------
    @cached_property
    def material_data(self) -> MaterialData:
        """The library material (`twistbeam.materials`)."""
        return material(self.material_name)

    @property
    def material(self) -> Material:
        """Elastic constants and density for the shell and beam models."""
        return section_material(self.material_data)

    @property
    def thickness(self) -> float:
        """Wall thickness [m] (every family has a constant wall, `T_mm`)."""
        return float(self.params.T_mm) * MM

    def _refuse(self, name: str, rule: str, note: str | None = None) -> None:
        raise FamilyError(field=f"{self.family}.{name}", value=getattr(self.params, name),
                          rule=rule, note=note)

    @abstractmethod
    def check_rules(self) -> None:
        """Raise `FamilyError` on the first broken manufacturing rule."""

    def check_bounds(self) -> None:
        """Raise `FamilyError` if a parameter lies outside the family's design box."""
        for name, (lo, hi) in self.Params.BOUNDS.items():
            v = float(getattr(self.params, name))
            if not lo * (1 - 1e-9) <= v <= hi * (1 + 1e-9):
                self._refuse(name, f"{lo:g} <= {name} <= {hi:g}", "design box")

    # -- geometry --------------------------------------------------------------------------
    @property
    @abstractmethod
    def path(self) -> MidPath:
        """The mid-section's midline [m] (x forward, z up)."""

    @property
    def closed(self) -> bool:
        return self.path.closed

    def mesh_rows(self, row_y: np.ndarray, n_across: int) -> np.ndarray:
        """(rows, nodes, 2) midline node positions (x, z) [m] of the shell mesh at each row
        y [m]; n_across elements round the section (a closed section has n_across nodes, an
        open one n_across + 1). Prismatic unless a family overrides it."""
        p = self.path
        pts = p.sample(p.counts_for(n_across)).points
        return np.repeat(pts[None], len(row_y), axis=0)

    # -- properties ------------------------------------------------------------------------
    @cached_property
    def properties(self) -> SectionProperties:
        """Properties of the mid-section (sectionproperties), SI."""
        return path_properties(self.path, self.thickness, self.material.rho)

    def mass(self) -> float:
        """Beam mass [kg]: area x density x length of the template's beam (families whose
        section varies along the beam override it)."""
        return self.properties.mass_per_length * self.template.length

    @cached_property
    def wall_geometry(self) -> WallGeometry:
        """Area, centroid and central second moments of the wall from its Gauss quadrature
        (`MidPath.wall_quadrature`: exact on the lines, the arcs' curvature factor included),
        in milliseconds, with no sectionproperties run (the surrogate's and the lumped links'
        geometry)."""
        pts, w = self.path.wall_quadrature(self.thickness)
        A = float(w.sum())
        c = (w @ pts) / A
        d = pts - c
        return WallGeometry(area=A, centroid=(float(c[0]), float(c[1])),
                            Ix=float(w @ (d[:, 1] ** 2)), Iz=float(w @ (d[:, 0] ** 2)),
                            Ixz=float(w @ (d[:, 0] * d[:, 1])))

    def monosymmetry_integrals(self, shear_centre: tuple[float, float]
                               ) -> tuple[float, float]:
        """(int x r^2 dA, int z r^2 dA) [m^5]: x, z from the centroid, r from `shear_centre`
        (the Wagner bending-twist coupling, `twistbeam.lumped.wagner`), by the wall
        quadrature."""
        pts, w = self.path.wall_quadrature(self.thickness)
        c = np.asarray(self.wall_geometry.centroid)
        r2 = np.sum((pts - np.asarray(shear_centre)) ** 2, axis=1)
        return float(w @ (r2 * (pts[:, 0] - c[0]))), float(w @ (r2 * (pts[:, 1] - c[1])))

    def thin_walled_J(self) -> float:
        """Open thin-walled torsion constant sum(b t^3) / 3 of the midline [m^4]."""
        return open_wall_J(self.path, self.thickness)

    def surrogate_name(self) -> str:
        """The surrogate that covers this section: its family's own, or a variant of it
        (`FamilyParams.SURROGATE_VARIANTS`; the U family's hat: 'hat')."""
        return self.params.surrogate_name(self.family)

    @cached_property
    def thin_walled_shear_centre(self) -> tuple[float, float]:
        """(x, z) [m] of the open midline's shear centre by Vlasov's thin-walled theory: the
        pole about which the sectorial coordinate is orthogonal to x and z over the wall
        (milliseconds, no sectionproperties; the arcs as fine chords). About the origin,
        d(omega)/ds = z t_x - x t_z; a pole (xp, zp) adds -zp x + xp z, so the least-squares
        fit omega ~ c0 + c1 x + c2 z gives the shear centre (-c2, c1). On the downward V
        within 0.13 mm of sectionproperties' (which has the wall's thickness)."""
        if self.closed:
            raise FamilyError(field="family", value=self.family,
                              rule="an open section (the thin-walled open shear centre)")
        pts = self.path.sample(self.path.fine_counts()).points
        d = np.diff(pts, axis=0)
        mid = 0.5 * (pts[1:] + pts[:-1])
        w = np.concatenate([[0.0], np.cumsum(mid[:, 1] * d[:, 0] - mid[:, 0] * d[:, 1])])
        ell = np.linalg.norm(d, axis=1)
        # the Gram matrix of piecewise-linear functions over the chords (exact, tridiagonal)
        n = len(pts)
        M = np.zeros((n, n))
        idx = np.arange(n - 1)
        np.add.at(M, (idx, idx), ell / 3.0)
        np.add.at(M, (idx + 1, idx + 1), ell / 3.0)
        np.add.at(M, (idx, idx + 1), ell / 6.0)
        np.add.at(M, (idx + 1, idx), ell / 6.0)
        B = np.column_stack([np.ones(n), pts[:, 0], pts[:, 1]])
        c = np.linalg.solve(B.T @ M @ B, B.T @ M @ w)
        return float(-c[2]), float(c[1])

    def key(self) -> dict[str, Any]:
        """Family, material and parameters (for files, reports, cache keys)."""
        return {"family": self.family, "material": self.material_name,
                **self.params.model_dump()}

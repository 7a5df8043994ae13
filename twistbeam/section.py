"""The open-V torsion-beam cross-section: midline geometry and section properties.

Section coordinates (docs/conventions.md §3): x forward, z up, origin at the virtual apex (the
intersection of the two legs' midlines). The V opens forward (+x); the upper leg rises at
+half_angle, the lower leg falls at -half_angle, and a circular arc of midline radius R,
tangent to both legs, rounds the apex. Wall thickness T is constant.

Properties come from `sectionproperties` (finite-element section analysis of the wall
polygon); thin-walled closed forms are given alongside so the two can be compared.
All values SI: m, m^2, m^4, m^6, kg/m.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from functools import cached_property, lru_cache
from typing import Literal

import numpy as np

from twistbeam.design import BeamTemplate, Design


@dataclass(frozen=True)
class Material:
    """Isotropic linear-elastic material. E, G [Pa], rho [kg/m^3]."""

    E: float = 206e9
    nu: float = 0.3
    rho: float = 7850.0

    @property
    def G(self) -> float:
        return self.E / (2.0 * (1.0 + self.nu))


STEEL = Material()


@dataclass(frozen=True)
class Midline:
    """Points along the section midline, ordered from the lower free edge to the upper one.

    points: (N, 2) coordinates (x, z) [m]; part: for each point-to-point segment, which part
    it belongs to ('lower', 'arc', 'upper').
    """

    points: np.ndarray
    part: tuple[str, ...]

    @property
    def segment_lengths(self) -> np.ndarray:
        return np.linalg.norm(np.diff(self.points, axis=0), axis=1)

    @property
    def length(self) -> float:
        return float(self.segment_lengths.sum())


@dataclass(frozen=True)
class SectionProperties:
    """Section properties in SI units, axes (x forward, z up) with origin at the virtual apex.

    area [m^2]; mass_per_length [kg/m]; centroid, shear_centre: (x, z) [m];
    J: St Venant torsion constant [m^4]; Iw: warping constant about the shear centre [m^6];
    Ix = int z^2 dA, Iz = int x^2 dA, Ixz = int x z dA about the centroid [m^4];
    Ip_sc = int r^2 dA and I4_sc = int r^4 dA about the shear centre [m^4], [m^6]
    (used by the Wagner large-twist formula).
    """

    area: float
    mass_per_length: float
    centroid: tuple[float, float]
    shear_centre: tuple[float, float]
    J: float
    Iw: float
    Ix: float
    Iz: float
    Ixz: float
    Ip_sc: float
    I4_sc: float

    @property
    def In_sc(self) -> float:
        """Wagner constant In = int r^4 dA - Ip^2 / A about the shear centre [m^6]."""
        return self.I4_sc - self.Ip_sc**2 / self.area

    def as_dict(self) -> dict[str, object]:
        return asdict(self)


@lru_cache(maxsize=8)
def _gauss_legendre(order: int) -> tuple[np.ndarray, np.ndarray]:
    """`order`-point Gauss-Legendre points and weights on [-1, 1], read-only (computed once:
    numpy's leggauss solves an eigenproblem, ~0.5 ms, per surrogate prediction otherwise)."""
    g, w = np.polynomial.legendre.leggauss(order)
    g.flags.writeable = w.flags.writeable = False
    return g, w


def outline_properties(shell: np.ndarray, holes: list[np.ndarray], T: float, density: float,
                       mesh_size: float,
                       polar_moments: Callable[[tuple[float, float]], tuple[float, float]]
                       ) -> SectionProperties:
    """Section properties of a wall outline from sectionproperties' geometric and warping
    analysis, for the open V and every family (`sections.properties.path_properties`).

    shell: counter-clockwise outline (K, 2) [m] (x, z); holes: inner outlines [m] (a closed
    wall); T: wall thickness [m] (the mesh's largest triangle is mesh_size T^2); density
    [kg/m^3] gives the mass per length; polar_moments(about) -> (int r^2 dA [m^4],
    int r^4 dA [m^6]) about the shear centre, from the caller's wall quadrature (the Wagner
    terms). Units of the result SI (m, m^2, m^4, m^6).
    """
    import shapely  # lazy: shapely (sectionproperties' geometry), for a section solve only

    # lazy: sectionproperties, for a section solve only
    from sectionproperties.analysis.section import Section as SpSection
    from sectionproperties.pre.geometry import Geometry

    # Work in millimetres: sectionproperties' mesher is better conditioned at O(1) sizes.
    poly = shapely.Polygon(shell * 1e3, [h * 1e3 for h in holes])
    T_mm = T * 1e3
    geom = Geometry(poly).create_mesh(mesh_sizes=[mesh_size * T_mm**2])
    sp = SpSection(geom)
    sp.calculate_geometric_properties()
    sp.calculate_warping_properties()
    area = sp.get_area() * 1e-6
    cx, cz = sp.get_c()
    ixx, iyy, ixy = sp.get_ic()
    scx, scz = sp.get_sc()
    ip, i4 = polar_moments((scx * 1e-3, scz * 1e-3))
    return SectionProperties(
        area=area, mass_per_length=area * density, centroid=(cx * 1e-3, cz * 1e-3),
        shear_centre=(scx * 1e-3, scz * 1e-3), J=sp.get_j() * 1e-12,
        Iw=sp.get_gamma() * 1e-18, Ix=ixx * 1e-12, Iz=iyy * 1e-12, Ixz=ixy * 1e-12,
        Ip_sc=ip, I4_sc=i4)


@dataclass(frozen=True)
class Section:
    """The open-V section of a `Design` on a `BeamTemplate`, with its properties.

    apex: 'arc' (the design's apex radius R) or 'sharp' (legs meet at the virtual apex; R is
    ignored, used to check the shear centre against the closed form).
    mesh_size: maximum triangle area of the sectionproperties mesh, as a fraction of T^2.
    """

    design: Design
    template: BeamTemplate = field(default_factory=BeamTemplate)
    material: Material = STEEL
    apex: Literal["arc", "sharp"] = "arc"
    mesh_size: float = 0.5

    # -- geometry ------------------------------------------------------------------------------
    @property
    def thickness(self) -> float:
        """Wall thickness T [m]."""
        return self.design.T

    @property
    def tangent_length(self) -> float:
        """Distance from the virtual apex to where the arc meets each leg [m]."""
        if self.apex == "sharp":
            return 0.0
        return self.design.R / math.tan(self.template.half_angle)

    @property
    def arc_angle(self) -> float:
        """Angle swept by the apex arc [rad] (pi - included angle)."""
        return 0.0 if self.apex == "sharp" else math.pi - self.template.included_angle

    def part_lengths(self) -> dict[str, float]:
        """Midline length of the lower straight part, the arc and the upper straight part [m]."""
        t = self.tangent_length
        return {
            "lower": self.design.L_lower - t,
            "arc": self.design.R * self.arc_angle,
            "upper": self.design.L_upper - t,
        }

    @property
    def midline_length(self) -> float:
        """Total midline length [m]."""
        return sum(self.part_lengths().values())

    def midline(self, n_lower: int = 8, n_arc: int = 4, n_upper: int = 8) -> Midline:
        """Midline points with the given number of segments on each part (arc ignored if sharp).

        The order runs from the lower free edge, towards the apex, round the arc, and out to
        the upper free edge.
        """
        a = self.template.half_angle
        d_low = np.array([math.cos(a), -math.sin(a)])
        d_up = np.array([math.cos(a), math.sin(a)])
        t = self.tangent_length
        # the legs' points as arrays (one product per leg, not per point: a surrogate
        # prediction builds ~6 midlines); the same operations in the same order per point
        i_low = np.arange(n_lower + 1, dtype=float)[:, None]
        L_lo = self.design.L_lower
        pts: list[np.ndarray] = [d_low * (L_lo - (L_lo - t) * i_low / n_lower)]
        parts = ["lower"] * n_lower
        if self.apex == "arc":
            R = self.design.R
            centre = np.array([R / math.sin(a), 0.0])
            half_sweep = 0.5 * self.arc_angle
            phi = np.linspace(math.pi + half_sweep, math.pi - half_sweep, n_arc + 1)
            arc = centre + R * np.column_stack([np.cos(phi), np.sin(phi)])
            pts.append(arc[1:])
            parts += ["arc"] * n_arc
        i_up = np.arange(1, n_upper + 1, dtype=float)[:, None]
        pts.append(d_up * (t + (self.design.L_upper - t) * i_up / n_upper))
        parts += ["upper"] * n_upper
        return Midline(np.concatenate(pts), tuple(parts))

    def wall_polygon(self, n_arc: int = 48) -> np.ndarray:
        """Closed outline of the wall (midline offset by +-T/2), (N, 2) [m], counter-clockwise."""
        T = self.design.T
        a = self.template.half_angle
        m = self.midline(1, n_arc, 1).points
        # Left normals of the traversal direction (lower edge -> arc -> upper edge), exact:
        # the legs' normals, the arc's radial direction; legs and arc are tangent-continuous.
        n_low = np.array([-math.sin(a), -math.cos(a)])
        n_up = np.array([-math.sin(a), math.cos(a)])
        if self.apex == "sharp":
            mitre = (n_low + n_up) / (1.0 + float(n_low @ n_up))
            normal = np.vstack([n_low, mitre, n_up])
        else:
            centre = np.array([self.design.R / math.sin(a), 0.0])
            radial = (m[1:-1] - centre) / self.design.R
            normal = np.vstack([n_low, radial, n_up])
        left = m + 0.5 * T * normal
        right = m - 0.5 * T * normal
        poly = np.vstack([left, right[::-1]])
        # shapely / sectionproperties want counter-clockwise outlines
        area2 = np.sum(poly[:, 0] * np.roll(poly[:, 1], -1) - np.roll(poly[:, 0], -1) * poly[:, 1])
        return poly if area2 > 0 else poly[::-1]

    # -- properties ----------------------------------------------------------------------------
    @cached_property
    def properties(self) -> SectionProperties:
        """Section properties from sectionproperties (geometric + warping analysis)."""
        return outline_properties(self.wall_polygon(), [], self.design.T, self.material.rho,
                                  self.mesh_size, self._polar_moments)

    def wall_quadrature(self, n_lower: int = 16, n_arc: int = 64, n_upper: int = 16,
                        order: int = 3, arc: Literal["chord", "angle"] = "chord"
                        ) -> tuple[np.ndarray, np.ndarray]:
        """Gauss points and area weights of the wall, per midline segment.

        The wall is the union of strips normal to the midline: `order`-point Gauss along
        each midline segment and through the thickness, with the strip's curvature factor
        (1 + dn / R) on the arc. Arc segments: arc='angle' places the points at Gauss angles
        with the arc-length weight (exact arc, for coarse arc segments such as a mesh's);
        arc='chord' (the section properties' scheme, kept so that their values do not move)
        projects the chord's Gauss points onto the arc with the chord-length weight, which
        differs from the exact arc by (dphi^2 / 24) per segment (1e-5 at 64 arc segments).
        Segments are those of `midline(n_lower, n_arc, n_upper)`, in its order.
        Returns points (S, order, order, 2) [m] (x, z) and weights (S, order, order) [m^2];
        the weights of one segment sum to that segment's wall area.
        """
        ml = self.midline(n_lower, n_arc, n_upper)
        T, R = self.design.T, self.design.R
        g, w = _gauss_legendre(order)
        p0, p1 = ml.points[:-1], ml.points[1:]
        L = np.linalg.norm(p1 - p0, axis=1)
        on_arc = np.array([part == "arc" for part in ml.part], dtype=bool)
        ps = 0.5 * (p0 + p1)[:, None, :] + 0.5 * g[None, :, None] * (p1 - p0)[:, None, :]
        tang = (p1 - p0) / L[:, None]
        nrm = np.repeat(np.column_stack([-tang[:, 1], tang[:, 0]])[:, None, :], order, axis=1)
        seg_len = L.copy()
        if self.apex == "arc" and on_arc.any():
            centre = np.array([R / math.sin(self.template.half_angle), 0.0])
            if arc == "angle":
                a0 = np.arctan2(*(p0[on_arc] - centre).T[::-1])
                a1 = np.arctan2(*(p1[on_arc] - centre).T[::-1])
                dphi = (a1 - a0 + math.pi) % (2.0 * math.pi) - math.pi  # the short way round
                phi = a0[:, None] + 0.5 * (1.0 + g)[None, :] * dphi[:, None]
                ps[on_arc] = centre + R * np.stack([np.cos(phi), np.sin(phi)], axis=-1)
                seg_len[on_arc] = R * np.abs(dphi)
            else:
                v = ps[on_arc] - centre
                ps[on_arc] = centre + R * v / np.linalg.norm(v, axis=-1, keepdims=True)
            nrm[on_arc] = (ps[on_arc] - centre) / R
        dn = 0.5 * g * T
        pts = ps[:, :, None, :] + dn[None, None, :, None] * nrm[:, :, None, :]
        jac = (0.25 * seg_len * T)[:, None, None] * np.ones((1, order, order))
        jac[on_arc] *= 1.0 + dn[None, None, :] / R  # the strip widens away from the arc centre
        return pts, w[None, :, None] * w[None, None, :] * jac

    def _polar_moments(self, about: tuple[float, float], n_arc: int = 64) -> tuple[float, float]:
        """int r^2 dA and int r^4 dA about a point [m^4, m^6] (`wall_quadrature`)."""
        pts, wts = self.wall_quadrature(16, n_arc, 16)
        r2 = np.sum((pts - np.asarray(about)) ** 2, axis=-1)
        return float(np.sum(wts * r2)), float(np.sum(wts * r2 * r2))

    # -- thin-walled closed forms (independent checks) -----------------------------------------
    def thin_walled_J(self) -> float:
        """Open thin-walled torsion constant sum(b t^3)/3 over the midline [m^4]."""
        return self.midline_length * self.design.T**3 / 3.0

    def thin_walled_area(self) -> float:
        """Midline length times thickness [m^2]."""
        return self.midline_length * self.design.T

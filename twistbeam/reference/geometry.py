"""Suspension geometry as the reference models need it (hardpoints, bushings, springs).

`SuspensionGeometry` is a plain, resolved description of one twist-beam axle in vehicle axes
(ISO 8855: x forward, y left, z up; origin midway between the wheel centres), SI units. Both
reference models (`fullfe`, `flexbody`) are built from it, so they see the same vehicle as the
lumped multibody model. `baseline_geometry()` is DESIGN.md section 4; `from_template` converts
the K&C stage's `SuspensionTemplate` when that is available, so all models share one input.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

DEG = math.pi / 180.0


@dataclass(frozen=True)
class Bushing:
    """Pivot bushing: centre [m], local frame rows (axis, radial 1, radial 2) and stiffness.

    k_axial, k_radial [N/m]; k_torsion (about the axis), k_conical [N m/rad].
    """

    centre: tuple[float, float, float]
    frame: tuple[tuple[float, float, float], ...]
    k_axial: float
    k_radial: float
    k_torsion: float
    k_conical: float

    def stiffness6(self) -> np.ndarray:
        """Diagonal of the 6x6 stiffness in the local frame: (axial, r1, r2, tors, con, con)."""
        return np.array([self.k_axial, self.k_radial, self.k_radial,
                         self.k_torsion, self.k_conical, self.k_conical])


@dataclass(frozen=True)
class Side:
    """One side of the axle (everything rigid with one trailing arm). Points in metres."""

    name: str                                 # 'left' (+y) or 'right' (-y)
    sign: int                                 # +1 left, -1 right
    pivot: tuple[float, float, float]         # bushing centre
    arm_end: tuple[float, float, float]       # spindle mount on the arm
    wheel_centre: tuple[float, float, float]
    spring_point: tuple[float, float, float]  # coil spring seat on the arm
    contact_patch: tuple[float, float, float]  # lateral-force point, fixed to the wheel
    beam_end_y: float                         # y of the beam end welded to this arm
    bushing: Bushing


@dataclass(frozen=True)
class SuspensionGeometry:
    """The axle: two sides, coil rate [N/m], beam placement (beam frame origin in vehicle axes)."""

    left: Side
    right: Side
    spring_rate: float
    beam_origin: tuple[float, float, float]   # vehicle position of the beam frame origin [m]
    beam_length: float
    source: dict = field(default_factory=dict)

    @property
    def sides(self) -> tuple[Side, Side]:
        return (self.left, self.right)

    @property
    def track(self) -> float:
        """Wheel-centre track [m]."""
        return self.left.wheel_centre[1] - self.right.wheel_centre[1]


def _side(sign: int, *, pivot, arm_end, wheel_centre, spring_point, patch_drop, beam_half,
          bushing_angle, k) -> Side:
    def m(p):
        return (p[0], sign * p[1], p[2])

    axis = np.array([math.sin(bushing_angle), sign * math.cos(bushing_angle), 0.0])
    r2 = np.array([0.0, 0.0, 1.0])
    r1 = np.cross(r2, axis)
    frame = tuple(tuple(float(v) for v in r) for r in (axis, r1, r2))
    wc = m(wheel_centre)
    return Side(
        name="left" if sign > 0 else "right", sign=sign, pivot=m(pivot), arm_end=m(arm_end),
        wheel_centre=wc, spring_point=m(spring_point),
        contact_patch=(wc[0], wc[1], wc[2] - patch_drop), beam_end_y=sign * beam_half,
        bushing=Bushing(m(pivot), frame, *k))


def baseline_geometry() -> SuspensionGeometry:
    """DESIGN.md section 4 (compact car), SI units."""
    mm = 1e-3
    k = (400e3, 2500e3, 8.0 / DEG, 200.0 / DEG)
    kw = dict(pivot=(470 * mm, 600 * mm, 25 * mm), arm_end=(0.0, 600 * mm, 0.0),
              wheel_centre=(0.0, 725 * mm, 0.0), spring_point=(60 * mm, 600 * mm, 0.0),
              patch_drop=300 * mm, beam_half=600 * mm, bushing_angle=20 * DEG, k=k)
    return SuspensionGeometry(left=_side(+1, **kw), right=_side(-1, **kw), spring_rate=25e3,
                              beam_origin=(150 * mm, 0.0, 0.0), beam_length=1.2,
                              source={"name": "baseline", "from": "DESIGN.md section 4"})

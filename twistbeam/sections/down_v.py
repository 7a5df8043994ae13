"""The downward-opening V: apex on top, two equal legs falling to the free edges.

Origin at the virtual apex (the legs' midlines meet there), z up; the V opens down (-z).
"""

from __future__ import annotations

import math
from typing import ClassVar

from pydantic import Field

from twistbeam.design import MM
from twistbeam.sections import rules
from twistbeam.sections.base import FamilyParams, FamilySection
from twistbeam.sections.geometry import MidPath, Piece


class DownVParams(FamilyParams):
    """Downward V: leg_mm [mm] midline length of each leg from the virtual apex, T_mm [mm]
    wall, R_mm [mm] midline apex radius, included_angle_deg [deg] between the legs."""

    leg_mm: float = Field(gt=0.0, allow_inf_nan=False)
    T_mm: float = Field(gt=0.0, allow_inf_nan=False)
    R_mm: float = Field(gt=0.0, allow_inf_nan=False)
    included_angle_deg: float = Field(90.0, gt=20.0, lt=160.0, allow_inf_nan=False)

    #: R starts at 10.5 mm: with the bend rule (R - T/2 >= 1 T) the thickest wall (7 mm)
    #: needs R >= 10.5 mm, so every corner of the box is feasible (a surrogate's
    #: Box-Behnken plan needs its whole box; at R 10 the T 7 edge is refused)
    BOUNDS: ClassVar[dict[str, tuple[float, float]]] = {
        "leg_mm": (60.0, 110.0), "T_mm": (3.0, 7.0), "R_mm": (10.5, 30.0),
        "included_angle_deg": (60.0, 120.0)}
    #: the campaign's bending loads, a fifth of the V's: the downward V bends vertically
    #: about its weak axis (the open V's strong one), and at the V's 1500 N m its 3 mm legs
    #: buckle locally in the FE (bb00, 60 mm legs: the Mx test stopped at 1187 N m; the
    #: family's finite strips give a factor 0.6 at the box's 3 mm, 120 deg corners). At
    #: 300 N m every corner of the box has a factor >= 3; the bending tests identify linear
    #: springs (their geometric nonlinearity moves the V's responses <= 0.3 %, docs/materials.md)
    CAMPAIGN_BEND_LOADS: ClassVar[tuple[float, float] | None] = (600.0, 300.0)


class DownV(FamilySection):
    """The downward-opening V."""

    family: ClassVar[str] = "down_v"
    Params: ClassVar[type[FamilyParams]] = DownVParams
    description: ClassVar[str] = "V opening downward, apex on top"

    @property
    def _p(self) -> DownVParams:
        assert isinstance(self.params, DownVParams)
        return self.params

    @property
    def half(self) -> float:
        """Half the included angle [rad] (each leg's angle to the vertical)."""
        return 0.5 * math.radians(self._p.included_angle_deg)

    @property
    def tangent_length(self) -> float:
        """Virtual apex to the arc's ends [m]."""
        return self._p.R_mm * MM / math.tan(self.half)

    def check_rules(self) -> None:
        p = self._p
        if p.R_mm - 0.5 * p.T_mm < rules.MIN_INNER_BEND_RADIUS_PER_T * p.T_mm:
            self._refuse("R_mm", f"R_mm - T_mm/2 >= {rules.MIN_INNER_BEND_RADIUS_PER_T:g} "
                         f"T_mm ({rules.inner_radius_rule()}; T_mm = {p.T_mm:g})")
        straight = p.leg_mm - self.tangent_length / MM
        if straight < rules.MIN_STRAIGHT_MM:
            self._refuse("leg_mm", f"leg_mm - R_mm/tan(angle/2) >= {rules.MIN_STRAIGHT_MM:g} "
                         f"(straight part {straight:.3g} mm)")

    @property
    def path(self) -> MidPath:
        p, h = self._p, self.half
        L, R, t = p.leg_mm * MM, p.R_mm * MM, self.tangent_length
        start = (-L * math.sin(h), -L * math.cos(h))
        return MidPath(start, 0.5 * math.pi - h, (
            Piece("line", L - t, part="left"),
            Piece("arc", R, -(math.pi - 2.0 * h), part="apex"),
            Piece("line", L - t, part="right")))

"""The U and the hat: a web on top, two legs down, and (hat) two flanges outward.

Origin at the middle of the web's midline, z up; the section opens down (-z). Dimensions
run between the virtual corners (where the straight midlines meet), as the V's legs do.
"""

from __future__ import annotations

import math
from typing import ClassVar

from pydantic import Field

from twistbeam.design import MM
from twistbeam.sections import rules
from twistbeam.sections.base import FamilyParams, FamilySection
from twistbeam.sections.geometry import MidPath, Piece

Q = 0.5 * math.pi


class UHatParams(FamilyParams):
    """U / hat: web_mm [mm] between the legs' midlines, height_mm [mm] from the web's midline
    to the legs' ends (a hat: to its flanges' midline), flange_mm [mm] from a leg's midline to
    the flange tip (0: a plain U), T_mm [mm] wall, R_mm [mm] midline radius of every bend."""

    web_mm: float = Field(gt=0.0, allow_inf_nan=False)
    height_mm: float = Field(gt=0.0, allow_inf_nan=False)
    flange_mm: float = Field(0.0, ge=0.0, allow_inf_nan=False)
    T_mm: float = Field(gt=0.0, allow_inf_nan=False)
    R_mm: float = Field(gt=0.0, allow_inf_nan=False)

    BOUNDS: ClassVar[dict[str, tuple[float, float]]] = {
        "web_mm": (60.0, 140.0), "height_mm": (40.0, 100.0), "flange_mm": (0.0, 35.0),
        "T_mm": (3.0, 6.0), "R_mm": (9.0, 20.0)}
    # R_mm >= 9: with the inner-bend rule R - T/2 >= T, the thickest wall (6 mm) needs R >= 9,
    # so every plain U in the box is feasible (a surrogate's DOE needs its whole box)
    # the surrogate and the campaign cover the plain U: a flange is 0 or >= R + 12 mm, a
    # jump no smooth interpolant spans (the hat needs its own campaign)
    SURROGATE_FIXED: ClassVar[dict[str, float]] = {"flange_mm": 0.0}
    # the hat's own surrogate ('hat', docs/families.md): flange_mm spans the flanges the rules
    # allow at the hat's fixed bend radius, flange - R >= 12 mm (the flat) up to the box's
    # 35 mm; R_mm is held at 10 mm (>= 9 mm, the 6 mm wall's bend rule, so every wall of the box
    # is feasible) to keep the V's 4-variable plan (31 FE designs; a 5-variable Box-Behnken
    # is 41 + held-out, past the shared machine's session). Its 20 deg twist-test buckling
    # factor (benchmarks/family_twist_buckling.py) is >= 2.9 over the whole plan: the
    # flanges stiffen the legs' free edges, whose buckling stopped five plain-U designs
    SURROGATE_VARIANTS: ClassVar[dict[str, tuple[dict[str, tuple[float, float]],
                                                 dict[str, float]]]] = {
        "hat": ({"web_mm": (60.0, 140.0), "height_mm": (40.0, 100.0),
                 "flange_mm": (22.0, 35.0), "T_mm": (3.0, 6.0)}, {"R_mm": 10.0})}

    def surrogate_name(self, family: str) -> str:
        """'hat' for a hat (flange_mm > 0), the family's own ('u_hat') for a plain U."""
        return "hat" if self.flange_mm > 0 else family


class UHat(FamilySection):
    """The U (flange_mm = 0) or hat section, opening down."""

    family: ClassVar[str] = "u_hat"
    Params: ClassVar[type[FamilyParams]] = UHatParams
    description: ClassVar[str] = "U (or hat with flanges) opening downward"

    @property
    def _p(self) -> UHatParams:
        assert isinstance(self.params, UHatParams)
        return self.params

    def check_rules(self) -> None:
        p = self._p
        if p.R_mm - 0.5 * p.T_mm < rules.MIN_INNER_BEND_RADIUS_PER_T * p.T_mm:
            self._refuse("R_mm", f"R_mm - T_mm/2 >= {rules.MIN_INNER_BEND_RADIUS_PER_T:g} "
                         f"T_mm ({rules.inner_radius_rule()}; T_mm = {p.T_mm:g})")
        leg_bends = 2.0 if p.flange_mm > 0 else 1.0
        for name, straight in (("web_mm", p.web_mm - 2.0 * p.R_mm),
                               ("height_mm", p.height_mm - leg_bends * p.R_mm)):
            if straight < rules.MIN_STRAIGHT_MM:
                self._refuse(name, f"straight part >= {rules.MIN_STRAIGHT_MM:g} mm between "
                             f"bends of R_mm = {p.R_mm:g} (it is {straight:.3g} mm)")
        if p.flange_mm > 0 and p.flange_mm - p.R_mm < rules.MIN_FLANGE_MM:
            self._refuse("flange_mm", f"flange_mm = 0 or flange_mm - R_mm >= "
                         f"{rules.MIN_FLANGE_MM:g} (flat for a weld or die; R_mm = "
                         f"{p.R_mm:g})")

    @property
    def path(self) -> MidPath:
        p = self._p
        W, H, F, R = p.web_mm * MM, p.height_mm * MM, p.flange_mm * MM, p.R_mm * MM
        core = (Piece("arc", R, -Q, part="bend"), Piece("line", W - 2 * R, part="web"),
                Piece("arc", R, -Q, part="bend"))
        if F == 0.0:
            return MidPath((-0.5 * W, -H), Q, (
                Piece("line", H - R, part="leg"), *core, Piece("line", H - R, part="leg")))
        return MidPath((-0.5 * W - F, -H), 0.0, (
            Piece("line", F - R, part="flange"), Piece("arc", R, Q, part="bend"),
            Piece("line", H - 2 * R, part="leg"), *core,
            Piece("line", H - 2 * R, part="leg"), Piece("arc", R, Q, part="bend"),
            Piece("line", F - R, part="flange")))

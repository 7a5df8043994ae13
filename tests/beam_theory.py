"""Test support (NOT a library model): a LumpedBeam from elementary beam theory.

Links: the library's prismatic links (`twistbeam.lumped.theory.links_from_geometry`). Hinges:
kx = E Ix / l, kz = E Iz / l, twist k = G J / l, placed at the shear centre or the centroid.
Why it is not folded into `twistbeam.lumped.theory`: the multibody and K&C tests need what the
library's beam-theory model (Wagner twist springs, unscaled) must not offer -- an exactly
LINEAR twist spring in either form ('eq1' with a = k, b = 1, or a 'table'), stiffnesses scaled
per axis (`scale`, e.g. a nearly free twist) and any twist spring substituted (`twist`), so
that the multibody results can be compared with linear closed forms.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from twistbeam.design import DESIGN_SPACE, Design
from twistbeam.lumped.beam import Hinge, LumpedBeam, TwistSpring
from twistbeam.lumped.theory import links_from_geometry
from twistbeam.section import STEEL, Section


def beam_theory_beam(design: Design | None = None, n: int = 24, length: float = 1.2,
                     kind: Literal["eq1", "table"] = "eq1",
                     placement: Literal["centroid", "shear_centre"] = "shear_centre",
                     scale: dict[str, float] | None = None,
                     twist: TwistSpring | None = None) -> LumpedBeam:
    """Beam-theory LumpedBeam; `scale` multiplies kx/kz/ky (e.g. {'ky': 1e-4}); `twist`
    overrides every hinge's twist spring."""
    design = design or DESIGN_SPACE.baseline()
    p = Section(design).properties
    scale = {"kx": 1.0, "kz": 1.0, "ky": 1.0, **(scale or {})}
    dl = length / n
    sx, sz = p.shear_centre if placement == "shear_centre" else p.centroid
    links = links_from_geometry(p.area, p.centroid, p.Ix, p.Iz, p.Ixz, STEEL.rho, length, n)
    k = scale["ky"] * STEEL.G * p.J / dl
    if twist is None:
        if kind == "eq1":
            twist = TwistSpring(kind="eq1", k=k, a=k, b=1.0, c1=0.05, c2=0.1)
        else:
            ang = np.array([0.0, 0.05, 0.1, 0.2, 0.4])
            twist = TwistSpring(kind="table", angles=ang.tolist(), moments=(k * ang).tolist())
    hinges = [Hinge(point=[sx, -length / 2 + (i + 1) * dl, sz],
                    kx=scale["kx"] * STEEL.E * p.Ix / dl, kz=scale["kz"] * STEEL.E * p.Iz / dl,
                    twist=twist) for i in range(n - 1)]
    return LumpedBeam(n=n, length=length, hinge_placement=placement, links=links, hinges=hinges,
                      provenance={"source": "beam theory (tests/beam_theory.py)",
                                  "design_mm": design.as_mm()})

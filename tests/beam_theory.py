"""Test support (NOT a library model): a LumpedBeam from elementary beam theory.

Links: mass rho A l, mass centre at the section centroid, inertia of a prismatic slice of
length l about its mass centre. Hinges: kx = E Ix / l, kz = E Iz / l, twist k = G J / l (linear,
as an 'eq1' spring with a = k, b = 1, which is exactly linear, or as a 'table'), placed at the
shear centre or the centroid. Used to develop and test the multibody code before identified
beams exist; the real model comes from `twistbeam.lumped.identify`.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from twistbeam.design import DESIGN_SPACE, Design
from twistbeam.lumped.beam import Hinge, Link, LumpedBeam, TwistSpring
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
    cx, cz = p.centroid
    sx, sz = p.shear_centre if placement == "shear_centre" else p.centroid
    m = STEEL.rho * p.area * dl
    rl = STEEL.rho * dl
    Ixx = rl * p.Ix + m * dl**2 / 12
    Izz = rl * p.Iz + m * dl**2 / 12
    Iyy = rl * (p.Ix + p.Iz)
    links = [Link(mass=m, com=[cx, -length / 2 + (i + 0.5) * dl, cz],
                  inertia=[Ixx, Iyy, Izz, 0.0, 0.0, rl * p.Ixz],
                  y_start=-length / 2 + i * dl, y_end=-length / 2 + (i + 1) * dl)
             for i in range(n)]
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

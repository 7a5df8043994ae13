"""A lumped beam of one material from the same beam of another: the material scaling.

A surrogate is trained on FE of one material (S355: 206 GPa, nu 0.3, 7850 kg/m^3). For a
linear-elastic shell at fixed geometry every identified quantity of the lumped model scales
with one of the factors of `twistbeam.materials.ElasticRatios` (docs/materials.md
"Scaling"); `scale_beam` applies them, here and nowhere else:

| quantity | factor | why |
|---|---|---|
| link mass, inertia | rho | |
| kx, kz (bending) | E | E I / l |
| twist spring M(theta): k0 theta | G | St Venant G J theta / l (k0 the initial slope) |
| twist spring M(theta) - k0 theta | E | Wagner's E In theta^3 / (2 l^3) |
| shear springs (x, z) | G | G A_s / l |
| axial spring (y) | E | E A / l |
| Wagner coupling c_x, c_z | E | E I chi / l |
| twist stress table s11, s22 | E | normal stress at a given twist angle |
| twist stress table s12 | G | St Venant shear stress G t theta' |
| stress per unit hinge load | 1 | stress at a given load |
| hinge points, links' geometry | 1 | geometry |

With the same nu (every material of the shipped library has nu = 0.3) E = G and the scaling
is exact also for the geometrically nonlinear FE: the equilibrium equations are homogeneous
in the stress, so the FE of material E at a given deformation has E / E0 times the forces
(checked against the FE itself: `benchmarks/material_scaling_check.py`). With another nu it
is an approximation: the part of the initial twist slope that the ends' warping restraint
gives (E Iw, not G J) is scaled by G instead of E, and the section's Poisson effects
(distortion, the plate stiffness 1 / (1 - nu^2)) are not scaled at all. Both errors are at
most `poisson_mismatch` = (1 + nu) / (1 + nu0) - 1 of the quantity (2.3 % for nu = 0.33);
the buckling factor is scaled by `plate` by the evaluation (`twistbeam.suspension.evaluation`).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from twistbeam.design import Design
from twistbeam.errors import InputError
from twistbeam.lumped.beam import Hinge, Link, LumpedBeam, TwistSpring
from twistbeam.lumped.stress import BeamStress
from twistbeam.materials import ElasticRatios, MaterialData, elastic_ratios
from twistbeam.section import STEEL, Material
from twistbeam.sections import FamilySection, make_section
from twistbeam.sections.open_v import OpenV
from twistbeam.surrogate.family_model import FamilySurrogate


class MaterialScaleError(InputError):
    """A beam cannot be scaled to the material asked (says why)."""


def ratios(built: Material, target: MaterialData) -> ElasticRatios:
    """The factors from the material a beam was built with to `target`."""
    return elastic_ratios(built.E, built.nu, built.rho, target)


def _twist(t: TwistSpring, r: ElasticRatios) -> TwistSpring:
    """M(theta) = G-part k0 theta + E-part (M - k0 theta) (module docstring)."""
    if t.kind == "table":
        th, m = t.table
        k0 = t.initial_stiffness
        new = r.G * k0 * th + r.E * (m - k0 * th)
        if np.any(np.diff(new) <= 0):
            raise MaterialScaleError(f"twist spring: scaled moments not increasing: rule "
                                     f"'|E/G - 1| = {abs(r.poisson_mismatch):.3g} small "
                                     "enough for a stiffening spring'")
        return TwistSpring(kind="table", angles=th.tolist(), moments=new.tolist())
    k, a, b, c1, c2 = t.eq1_parameters
    # the power-law branch takes the table rule's factor at c2 (the linear part G, the rest E)
    lin = k * c2
    total = a * c2**b
    fa = (r.G * lin + r.E * (total - lin)) / total
    return TwistSpring(kind="eq1", k=r.G * k, a=fa * a, b=b, c1=c1, c2=c2)


def _hinge(h: Hinge, r: ElasticRatios) -> Hinge:
    tr = None if h.translational is None else [
        r.G * h.translational[0], r.E * h.translational[1], r.G * h.translational[2]]
    return Hinge(point=list(h.point), kx=r.E * h.kx, kz=r.E * h.kz, twist=_twist(h.twist, r),
                 twist_alternative=None if h.twist_alternative is None
                 else _twist(h.twist_alternative, r),
                 translational=tr, twist_bending=[r.E * c for c in h.twist_bending])


def _link(k: Link, r: ElasticRatios) -> Link:
    return Link(mass=r.rho * k.mass, com=list(k.com), inertia=[r.rho * v for v in k.inertia],
                y_start=k.y_start, y_end=k.y_end)


def _stress(st: BeamStress, r: ElasticRatios) -> BeamStress:
    a = st.arrays()
    twist = a["twist"] * np.array([r.E, r.E, r.G])  # s11, s22 normal; s12 shear
    return BeamStress.from_arrays(a["angles"], twist, a["unit"], a["points"], a["surfaces"],
                                  st.end_distance, {**st.provenance,
                                                    "material_scale": r.model_dump()})


def scale_beam(beam: LumpedBeam, built: Material, target: MaterialData) -> LumpedBeam:
    """`beam` (built with the material `built`) as a beam of `target` (module docstring);
    its provenance names the target material and the factors. The same beam object when
    nothing changes."""
    r = ratios(built, target)
    if r.identity:
        return beam
    prov = beam.provenance.model_copy(update={"material": {
        "name": target.name, "E": target.E, "nu": target.nu, "density": target.density,
        "from": {"E": built.E, "nu": built.nu, "rho": built.rho}, "ratios": r.model_dump()}})
    return LumpedBeam(n=beam.n, length=beam.length, hinge_placement=beam.hinge_placement,
                      links=[_link(k, r) for k in beam.links],
                      hinges=[_hinge(h, r) for h in beam.hinges], provenance=prov,
                      stress=None if beam.stress is None else _stress(beam.stress, r))



def family_prediction(sur: FamilySurrogate, section: FamilySection) -> LumpedBeam:
    """A family surrogate's beam of `section` in the section's own material: predicted for
    the same parameters in the training material, then scaled (`scale_beam`); its
    provenance's family key names the section's material."""
    trained = sur.samples[0][1]
    if section.material == trained.material:
        return sur.predict(section)
    same = make_section(section.family, section.params.model_dump(), trained.material_name,
                        section.template)
    beam = scale_beam(sur.predict(same), trained.material, section.material_data)
    beam.provenance = beam.provenance.model_copy(update={"family": section.key()})
    return beam


def v_prediction(beam_model: Callable[[Design], LumpedBeam], section: OpenV,
                 built: Material = STEEL) -> LumpedBeam:
    """The V's beam model (any: surrogate, theory, fe; built for `built`, the project's
    steel) for the V `section`, scaled to the section's material."""
    return scale_beam(beam_model(section.design), built, section.material_data)

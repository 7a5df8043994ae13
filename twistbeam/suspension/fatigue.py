"""Fatigue of the beam-to-arm weld in the suspension: the spectrum's hinge states from the
strength cases' solves, damage at the hot spot (`twistbeam.fatigue`, docs/fatigue.md).

`FatigueSettings` (a case file's `[kc.fatigue]`): the spectrum (a shipped name or a .toml
path; None: the vehicle's `fatigue_spectrum`), the weld detail (its IIW hot-spot FAT class
from the vehicle's material, `twistbeam.materials`), an optional FAT override and the damage
rule. The roll, lateral and cornering hinge states are the strength cases'
(`twistbeam.suspension.stress`, solved for +-load anyway); braking events need one more
static solve (rearward force at both contact patches, at the spectrum's largest braking
force).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from twistbeam.errors import InputError
from twistbeam.fatigue.damage import FatigueResult, LoadBasis, evaluate
from twistbeam.fatigue.sn import Rule, SNCurve
from twistbeam.fatigue.spectrum import get_spectrum
from twistbeam.fatigue.stress_measure import FirstStationStress, HotSpotModel
from twistbeam.lumped.stress import HingeState
from twistbeam.materials import material
from twistbeam.suspension.model import SIDES, SuspensionModel, WheelLoads
from twistbeam.suspension.stress import CaseStress, StressLoadCases, hinge_state


class FatigueSettings(BaseModel):
    """Fatigue evaluation settings (module docstring)."""

    model_config = ConfigDict(extra="forbid")

    spectrum: str | None = Field(None, description="shipped spectrum name or .toml path; "
                                 "None: the vehicle's")
    detail: Literal["load_carrying", "non_load_carrying"] = Field(
        "load_carrying", description="IIW hot-spot detail: the beam-end fillet weld carries "
        "the beam's load into the arm (FAT 90 steel)")
    fat_MPa: float | None = Field(None, gt=0, le=500, description="FAT class override [MPa]")
    rule: Rule = Field("haibach", description="damage rule below the knee (twistbeam.fatigue.sn)")
    refine: int = Field(4, ge=1, le=1000, description="points counted by rainflow")


def stacked(h: HingeState) -> np.ndarray:
    """(5, H) twist, Mx, Mz, Vx, Vz."""
    return np.vstack([h.twist, h.Mx, h.Mz, h.Vx, h.Vz])


def braking_path(braking_ref: float) -> dict | None:
    """The `solve` arguments of the braking solve at braking_ref [N] per wheel (None if 0):
    one load step -- the braking force is small (<= 0.9 g) and the solve converges to the same
    equilibrium as the strength cases' two steps (hinge states within 2.4e-4 of the largest,
    the solver's tolerance)."""
    if not braking_ref > 0.0:
        return None
    loads = {name: WheelLoads(contact=(-braking_ref, 0.0, 0.0)) for name in SIDES}
    return {"left": (0.0, 0.0, 1), "right": (0.0, 0.0, 1), "loads": loads, "ramp": 1,
            "test": "fatigue braking"}


def braking_force(settings: FatigueSettings, template_spectrum: str) -> float:
    """The spectrum's largest braking force per wheel [N] (events and histories)."""
    spec, hist = get_spectrum(settings.spectrum or template_spectrum)
    braking = [abs(e.braking_force_N) for e in spec.events]
    braking += [float(np.abs(h[:, 2]).max()) for h in hist]
    return max(braking, default=0.0)


def load_basis(model: SuspensionModel, solved: dict[str, CaseStress], cases: StressLoadCases,
               braking_ref: float) -> LoadBasis:
    """Reference hinge states: the roll, lateral and cornering cases' (+- load), and a
    braking solve at braking_ref [N] per wheel (none if 0)."""
    roll, lat, corner = (solved[c].hinges for c in ("roll", "lateral", "cornering"))
    if roll is None or lat is None or corner is None:
        raise InputError("strength cases without hinge states: rule 'solved by case_stress'")
    brake = None
    path = braking_path(braking_ref)
    if path is not None:
        model.solve(**path)
        brake = stacked(hinge_state(model))
    sl, _sr, fl, _fr = cases.loads("cornering")  # opposite stroke = the left wheel's
    return LoadBasis(roll_plus=stacked(roll[0]), roll_minus=stacked(roll[1]),
                     lateral_plus=stacked(lat[0]), lateral_minus=stacked(lat[1]),
                     braking=brake, s_ref=cases.roll_stroke, F_ref=cases.lateral_force,
                     B_ref=braking_ref, corner_plus=stacked(corner[0]),
                     corner_minus=stacked(corner[1]), sc_ref=sl, Fc_ref=fl)


def sn_curve(settings: FatigueSettings, material_name: str, thickness: float) -> SNCurve:
    """The IIW hot-spot S-N curve of the weld (material's FAT class unless overridden)."""
    mat = material(material_name)
    fat = settings.fat_MPa * 1e6 if settings.fat_MPa is not None else mat.fat(settings.detail)
    return SNCurve(fat=fat, rule=settings.rule, thickness=thickness,
                   thickness_exponent=mat.thickness_exponent)


def fatigue_result(model: SuspensionModel, solved: dict[str, CaseStress],
                   cases: StressLoadCases, settings: FatigueSettings,
                   hot_spot: HotSpotModel | None = None,
                   material_name: str | None = None) -> FatigueResult:
    """Damage of the spectrum at the hot spot: `hot_spot` (the design's IIW weld-toe model),
    or, if None, the interim stress measure `FirstStationStress` (labelled as such).
    material_name: the beam's material, whose weld FAT class and thickness exponent set the
    S-N curve (None: the vehicle's `material`)."""
    beam = model.beam
    if beam.stress is None:
        raise InputError("LumpedBeam.stress is None: rule 'a beam with a stress model'")
    template = model.template
    spec, hist = get_spectrum(settings.spectrum or template.fatigue_spectrum)
    basis = load_basis(model, solved, cases, braking_force(settings, template.fatigue_spectrum))
    hs = hot_spot or FirstStationStress(beam.stress)
    t = float(beam.stress.provenance.get("thickness_m", 0.0055))
    sn = sn_curve(settings, material_name or template.material, t)
    return evaluate(hs, basis, spec, hist, sn, refine=settings.refine)

"""Batch rows of any section family and material (`family`, `material` columns).

A batch row names its section family (default ``open_v``, today's V, whose columns are
L_upper, L_lower, T, R with `units`) and its material (default ``S355``, from
`twistbeam.materials`); the other families' columns are their parameters, named with their
units (`twistbeam.sections`, e.g. ``web_mm``). Every row is checked before any work: the
family's parameters, its manufacturing rules and the material, each problem naming the row,
the field, the value and the rule.

What can be evaluated: the V's beam models (the shipped surrogate, beam theory, the FE
identification) are built for the open V in S355; a V of another library material goes
through the same beam model, scaled to its material (`twistbeam.surrogate.material_scale`:
stiffness with E and G, mass with the density; its weld FAT class, buckling and, in an
optimisation, its yield enter the responses and bounds). A row of another family is
evaluated through its own surrogate (`twistbeam.surrogate.family_model`, shipped for the
plain U and, as the surrogate 'hat', for the U family's hat at its 10 mm bends) when one
exists and covers the row (its box, its fixed parameters, the vehicle's beam), in any
library material by the same scaling; its record then has the mass of the predicted beam
and the K&C and stress responses, like a V row. Any other row (a family without a
surrogate, a hat outside the hat surrogate's box) is not evaluated: its record carries its
mass (the family's section area x the material's density x the vehicle's beam length), its section's
area and J, and an error saying why. No surrogate of the V is ever used for another
family.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from twistbeam.design import BeamTemplate, Design
from twistbeam.errors import InputError
from twistbeam.lumped.beam import LumpedBeam
from twistbeam.materials import DEFAULT_MATERIAL, material
from twistbeam.sections import FAMILIES, FamilySection, make_section
from twistbeam.sections.open_v import OpenV
from twistbeam.surrogate.family_model import FamilySurrogate, FamilySurrogateError
from twistbeam.surrogate.material_scale import family_prediction, v_prediction

V_FAMILY = "open_v"
FAMILY_COLUMNS: tuple[str, ...] = ("family", "material")
# parameter columns of the families other than the V (the V keeps today's columns)
PARAMETER_COLUMNS: tuple[str, ...] = tuple(dict.fromkeys(
    n for name, cls in FAMILIES.items() if name != V_FAMILY for n in cls.Params.model_fields))
_ROW_META = ("units", "name", "enforce_bounds")

REFUSED_RULE = ("a family with a beam model: the V's (surrogate, theory, fe) or the family's "
                "own shipped surrogate (the plain U; the hat at R_mm = 10; the downward V), in "
                "any library material by the material scaling (docs/families.md, "
                "docs/materials.md)")


@dataclass(frozen=True)
class FamilyDesign:
    """A checked batch row that today's beam models cannot evaluate: a non-V family or a
    material other than S355. `section` is built on the default beam template (its rules
    checked); `on(template)` rebuilds it on the vehicle's beam."""

    name: str
    family: str
    material: str
    params: dict[str, float]
    where: str
    section: FamilySection

    def on(self, template: BeamTemplate) -> FamilySection:
        """The section on a vehicle's beam template (FamilyError if a rule breaks there)."""
        return make_section(self.family, self.params, self.material, template)

    def record(self, template: BeamTemplate) -> dict[str, Any]:
        """Its output record: parameters, mass [kg] from area x density x beam length, the
        section's area [mm^2] and J [mm^4], and the refusal as its error."""
        sec = self.on(template)
        p = sec.properties
        return {"name": self.name, "family": self.family, "material": self.material,
                **self.params, "mass_kg": sec.mass(), "area_mm2": p.area * 1e6,
                "J_mm4": p.J * 1e12,
                "error": f"family = {self.family!r}, material = {self.material!r}: not "
                         f"evaluated: rule '{REFUSED_RULE}'"}


def evaluate_family_design(d: FamilyDesign, template: BeamTemplate,
                           responses: Callable[[LumpedBeam], Mapping[str, float]],
                           surrogates: dict[str, FamilySurrogate | None],
                           case: Any = None,
                           v_model: Callable[[Design], LumpedBeam] | None = None
                           ) -> dict[str, Any]:
    """The record of a family row: through its family's surrogate and `responses` (the K&C
    responses model) when the surrogate covers it, else `FamilyDesign.record` (mass and
    section only) with the reason. A row in a material other than the beam model's is
    predicted in that model's material and scaled (`twistbeam.surrogate.material_scale`).
    A V row (a V of another material than S355) goes through `v_model`, the V's beam model
    (None: not evaluated). case: a `ResolvedCase` (f1, f2 and its terms added)."""
    rec = d.record(template)
    sur = surrogates.get(d.section.surrogate_name())  # a hat: the 'hat' surrogate
    if (d.family == V_FAMILY and v_model is None) or (d.family != V_FAMILY and sur is None):
        return rec
    try:
        if d.family == V_FAMILY:
            assert v_model is not None
            section = d.on(template)
            assert isinstance(section, OpenV)
            beam, model_name = v_prediction(v_model, section), "the V's beam model"
        else:
            assert sur is not None
            if abs(template.length - sur.length) > 1e-9:
                raise FamilySurrogateError(f"beam length {template.length * 1e3:g} mm: rule "
                                           f"'the family surrogate's {sur.length * 1e3:g} mm'")
            beam = family_prediction(sur, d.on(template))
            model_name = f"family surrogate {sur.id}"
        resp = dict(responses(beam))
    except InputError as e:
        rec["error"] = (f"family = {d.family!r}, material = {d.material!r}: not evaluated: "
                        f"its beam model refuses it: {e}")
        return rec
    return _evaluated(rec, beam, model_name, resp, case)


def _evaluated(rec: dict[str, Any], beam: LumpedBeam, model_name: str,
               resp: dict[str, float], case: Any) -> dict[str, Any]:
    """A family row's record with its predicted beam's mass and responses."""
    rec = {k: v for k, v in rec.items() if k != "error"}
    scaled = beam.provenance.material is not None
    rec.update(mass_kg=beam.mass, beam_model=model_name + (
        f", scaled to {rec['material']} (material_scale)" if scaled else ""), **resp)
    if case is not None:
        terms = case.terms(resp)
        rec["f1_mass_kg"] = beam.mass
        rec["f2_deviation"] = float(sum(terms))
        rec.update({f"term_{n}": t for n, t in zip(case.names, terms, strict=True)})
    rec["error"] = ""
    return rec


def split_family(raw: dict[str, Any]) -> tuple[str, str, dict[str, Any]]:
    """(family, material, the rest) of a raw row (an empty cell: the default)."""
    rest = dict(raw)
    fam = rest.pop("family", None) or V_FAMILY
    mat = rest.pop("material", None) or DEFAULT_MATERIAL
    return str(fam), str(mat), rest


def check_material(name: str) -> str | None:
    """None if the material is in the library, else the problem's text."""
    try:
        material(name)
    except InputError as e:
        return str(e)
    return None


def validate_family_row(where: str, family: str, mat: str, raw: dict[str, Any],
                        default_name: str) -> tuple[FamilyDesign | None, list[str]]:
    """A non-V row: its parameters, rules and material checked (problems as text lines)."""
    if family not in FAMILIES:
        return None, [f"{where}: family = {family!r}: rule 'one of {', '.join(FAMILIES)}'"]
    units = raw.get("units", "mm")
    if units != "mm":
        return None, [f"{where}: units = {units!r}: rule 'family {family}: its parameters "
                      "are in the units of their names (units = mm)'"]
    name = raw.get("name") or default_name
    params = {k: v for k, v in raw.items() if k not in _ROW_META}
    problem = check_material(mat)
    if problem:
        return None, [f"{where}: {problem}"]
    try:
        sec = make_section(family, params, mat)
    except InputError as e:
        return None, [f"{where}: {e}"]
    return FamilyDesign(str(name), family, mat, params, where, sec), []


def as_number(cell: str) -> float | str:
    """A CSV cell as a float when it reads as one (else as written, for the message)."""
    try:
        v = float(cell)
    except ValueError:
        return cell
    return v if math.isfinite(v) or cell.strip().lower() in ("nan", "inf", "-inf") else cell

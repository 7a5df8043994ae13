"""The Families tab as plain functions: a section family and a material picked, the family's
own parameters (names, units, design box from `twistbeam.sections`), the section checked by
the family's rules, its drawing and 3-D beam, its section properties, and its K&C and strength
metrics where the family has a surrogate.

Nothing here defines a family, a rule or a property: the section is
`twistbeam.sections.make_section` on the session's vehicle beam; the properties are
sectionproperties' (`FamilySection.properties`); the mass per metre is the area times the
library material's density (`twistbeam.materials`); the metrics are the V's shipped surrogate
(the open V in S355, as the Design tab) or, for any other row, `twistbeam.batch_families.
evaluate_family_design`, the `twistbeam evaluate` path: the V's or the family's own shipped
surrogate where one covers the section (another material by the material scaling), else the
reason it is not evaluated. A broken rule is the library's
one line (field, value, rule). The tab keeps no state in the server: every view is computed
from the fields of the browser tab and its session's vehicle; the caches below are keyed by
content (family, parameters, material, beam) and shared read-only."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

from dash import html

from twistbeam.batch_families import FamilyDesign, evaluate_family_design
from twistbeam.design import BeamTemplate, Design
from twistbeam.errors import TwistbeamError
from twistbeam.materials import DEFAULT_MATERIAL, material, material_names
from twistbeam.metrics import METRICS
from twistbeam.report.family_plot import EXAMPLES
from twistbeam.sections import FAMILIES, FamilyError, FamilySection, make_section
from twistbeam.sections.tube import Tube
from twistbeam.surrogate.family_model import FamilySurrogate, load_shipped_family
from twistbeam.webapp.family_figures import family_beam_figure, family_section_figure
from twistbeam.webapp.figures import Figure
from twistbeam.webapp.session import SessionState, Workspace
from twistbeam.webapp.tables import fmt, response_rows

DEFAULT_FAMILY = "open_v"
#: the fields' starting values: docs/families.md's examples, but the plain U (the U's
#: surrogate covers the plain U only, so the tab opens on a U it can evaluate)
START: dict[str, dict[str, float]] = {
    **{f: dict(p) for f, (p, _) in EXAMPLES.items()},
    "u_hat": {"web_mm": 100.0, "height_mm": 70.0, "flange_mm": 0.0, "T_mm": 4.0, "R_mm": 10.0}}
NO_SURROGATE = "no surrogate for this family yet"

#: what the tab's numbers leave out (shown on the page, beside the numbers)
LEAVES_OUT = (
    "Section properties are those of the nominal mid-section (sectionproperties on the "
    "exact lines and arcs of the family's midline, offset by T/2): no forming thinning, "
    "springback, residual stress, corner radii other than the family's own, welds or the "
    "junction to the trailing arms. Mass per metre is area x the material's density; the "
    "beam mass is that times the vehicle's beam length (the tube's uses the mid-section's "
    "area all along: its round end's differs by about 0.1 %). The tube's transition is a "
    "geometric blend, not a forming simulation. K&C and stresses come from a surrogate of "
    "FE-identified lumped beams: the open V's or a family's own where one is shipped (today "
    "the plain U, trained on a partial campaign whose errors are not within the V's: "
    "docs/families.md), trained in S355; another material's beam is that beam scaled (its "
    "stiffness with E and G, its mass with the density: docs/materials.md), not a campaign "
    "of its own. Linear-elastic, quasi-static; fatigue and buckling are not shown here.")


def units(name: str) -> str:
    """The unit a parameter's name carries (``_mm``, ``_deg``)."""
    for suffix, unit in (("_mm", "mm"), ("_deg", "deg")):
        if name.endswith(suffix):
            return unit
    return ""


@dataclass(frozen=True)
class FieldSpec:
    """One parameter of a family as a field: name, unit, design box, slider step, start."""

    name: str
    unit: str
    lower: float
    upper: float
    step: float
    start: float


def field_specs(family: str) -> list[FieldSpec]:
    """The family's parameters in their model's order, with the family's own box
    (FamilyError for an unknown family)."""
    if family not in FAMILIES:
        raise FamilyError(field="family", value=family, rule=f"one of {', '.join(FAMILIES)}")
    fields = FAMILIES[family].Params.model_fields
    bounds = FAMILIES[family].Params.BOUNDS
    own = [n for n in FAMILIES[family].Params.__annotations__ if n in fields]
    out = []
    for name in [*own, *(n for n in fields if n not in own)]:  # as the family declares them
        lo, hi = bounds[name]
        step = 10.0 ** math.floor(math.log10((hi - lo) / 20.0))
        start = START[family].get(name, fields[name].default)  # else the model's default
        out.append(FieldSpec(name, units(name), lo, hi, step, float(start)))
    return out


def family_options() -> list[dict[str, str]]:
    return [{"label": f"{name}: {cls.description}", "value": name}
            for name, cls in FAMILIES.items()]


def material_options() -> list[dict[str, str]]:
    out = []
    for name in material_names():
        m = material(name)
        out.append({"label": f"{name} ({m.density:g} kg/m3, E {m.E / 1e9:g} GPa, yield "
                             f"{m.yield_strength / 1e6:g} MPa)", "value": name})
    return out


def read_values(family: str, names: list[str], values: list[Any]) -> dict[str, float]:
    """The fields as numbers (`FamilyError` naming the field of the first one that is not a
    finite number); the names must be the family's parameters."""
    specs = [s.name for s in field_specs(family)]
    if list(names) != specs:
        raise FamilyError(field=f"{family} fields", value=list(names),
                          rule=f"the family's parameters {', '.join(specs)}")
    out = {}
    for n, v in zip(names, values, strict=True):
        try:
            x = float(v)
        except (TypeError, ValueError):
            raise FamilyError(field=f"{family}.{n}", value=v, rule="a number") from None
        if not math.isfinite(x):
            raise FamilyError(field=f"{family}.{n}", value=v, rule="a finite number")
        out[n] = x
    return out


@lru_cache(maxsize=64)
def _section(family: str, params: tuple[tuple[str, float], ...], mat: str,
             beam: BeamTemplate) -> FamilySection:
    """A checked section; cached by content, so its sectionproperties run (1-3 s) is done
    once per section and shared by every session that asks for it."""
    return make_section(family, dict(params), mat, beam)


def section_of(family: str, params: dict[str, float], mat: str,
               beam: BeamTemplate) -> FamilySection:
    """The section of the fields on the vehicle's beam (FamilyError / MaterialError)."""
    return _section(family, tuple(params.items()), mat, beam)


@lru_cache(maxsize=8)
def shipped_surrogate(family: str) -> FamilySurrogate | None:
    """The family's shipped surrogate (read once; read-only), None if none is shipped."""
    return load_shipped_family(family)


def properties_rows(section: FamilySection) -> list[tuple[str, str, str, float]]:
    """(id, quantity, unit, value) of the section's properties: sectionproperties' area, J,
    I and shear centre; mass per metre from the material's density; beam mass."""
    p = section.properties
    rho = section.material_data.density
    rows = [("area", "area A", "mm2", p.area * 1e6),
            ("mass_per_m", f"mass per metre (A x {rho:g} kg/m3)", "kg/m", p.area * rho),
            ("beam_mass", f"beam mass ({section.template.length * 1e3:g} mm)", "kg",
             section.mass()),
            ("J", "torsion constant J (St Venant)", "mm4", p.J * 1e12),
            ("Ix", "second moment Ix (about x, vertical bending)", "mm4", p.Ix * 1e12),
            ("Iz", "second moment Iz (about z, fore-aft bending)", "mm4", p.Iz * 1e12),
            ("Iw", "warping constant Iw", "mm6", p.Iw * 1e18),
            ("centroid_x", "centroid x", "mm", p.centroid[0] * 1e3),
            ("centroid_z", "centroid z", "mm", p.centroid[1] * 1e3),
            ("sc_x", "shear centre x", "mm", p.shear_centre[0] * 1e3),
            ("sc_z", "shear centre z", "mm", p.shear_centre[1] * 1e3)]
    if isinstance(section, Tube):
        e = section.end_properties
        rows += [("end_area", "round end: area A", "mm2", e.area * 1e6),
                 ("end_J", "round end: J", "mm4", e.J * 1e12)]
    return rows


def _shown(key: str, v: float, section: FamilySection) -> str:
    """A property as printed: a coordinate within 1e-6 of the section's size (the square
    root of its area) from 0 as 0; sectionproperties' mesh puts a symmetric section's
    centroid and shear centre 1e-15 to 1e-7 of its size off the symmetry plane."""
    size_mm = math.sqrt(section.properties.area) * 1e3
    if key.startswith(("centroid", "sc_")) and abs(v) < 1e-6 * size_mm:
        v = 0.0
    return fmt(v, 5)


def properties_table(section: FamilySection) -> html.Table:
    body = [html.Tr([html.Td(label), html.Td(unit),
                     html.Td(_shown(key, v, section), id=f"fam-prop-{key}", className="num")])
            for key, label, unit, v in properties_rows(section)]
    return html.Table([html.Thead(html.Tr([html.Th(h) for h in ("property", "unit",
                                                                 "value")])),
                       html.Tbody(body)], id="fam-properties-table", className="grid")


@dataclass(frozen=True)
class Metrics:
    """The section's evaluated metrics (None: not evaluated) and what the tab says of them."""

    responses: dict[str, float] | None
    model: str
    note: str


def metrics_of(ws: Workspace, session: SessionState, section: FamilySection,
               params: dict[str, float]) -> Metrics:
    """K&C and strength metrics of the section in the session's vehicle: the open V in S355
    by the V's surrogate (the Design tab's numbers), any other section as `twistbeam evaluate`
    does (`evaluate_family_design`): its family's surrogate where one covers it."""
    engine = ws.engine(session.vehicle)
    fam, mat = section.family, section.material_name
    if fam == "open_v" and mat == DEFAULT_MATERIAL:
        d = Design.from_mm(params["L_upper_mm"], params["L_lower_mm"], params["T_mm"],
                           params["R_mm"])
        try:
            res = engine.evaluate(d)
        except TwistbeamError as e:
            return Metrics(None, engine.model_name, f"not evaluated: {e}")
        return Metrics(res.responses, engine.model_name, "")
    name = section.surrogate_name()  # the family's own, or a variant's (the U's hat: 'hat')
    sur = shipped_surrogate(name) if fam != "open_v" else None
    row = FamilyDesign("design", fam, mat, dict(params), "families tab", section)
    rec = evaluate_family_design(row, section.template,
                                 lambda beam: engine.evaluate_beam(beam)[1], {name: sur},
                                 v_model=engine.beam_model)
    if rec["error"]:
        lead = f"{NO_SURROGATE} ({fam}): " if sur is None and fam != "open_v" else ""
        return Metrics(None, "", f"{lead}{rec['error']}")
    resp = {k: float(v) for k, v in rec.items() if k in METRICS}
    of = (f"{fam} {rec.get('beam_model', '')} ({sur.meta.get('samples', len(sur.samples))} "
          "FE designs)" if sur is not None else f"{engine.model_name}: {rec.get('beam_model')}")
    return Metrics(resp, f"{of}, vehicle '{engine.template.name}'", "")


def metrics_table(m: Metrics) -> html.Div:
    if m.responses is None:
        return html.Div(m.note, id="fam-metrics-note", className="message note")
    body = [html.Tr([html.Td(label), html.Td(unit),
                     html.Td(fmt(m.responses[key]), id=f"fam-resp-{key}", className="num")])
            for key, label, unit in response_rows(m.responses)]
    return html.Div([
        html.Div(f"beam model: {m.model}", id="fam-metrics-model", className="small-label"),
        html.Table([html.Thead(html.Tr([html.Th(h) for h in ("metric", "unit", "value")])),
                    html.Tbody(body)], id="fam-metrics-table", className="grid")])


@dataclass(frozen=True)
class FamilyView:
    section: Figure
    beam: Figure
    properties: html.Table
    metrics: html.Div
    message: str


def box_note(section: FamilySection) -> str:
    """'' inside the family's design box, else which parameter is outside (a section outside
    the box is valid: only no surrogate or optimiser covers it)."""
    try:
        section.check_bounds()
    except FamilyError as e:
        return f"; outside the design box: {e}"
    return ""


def family_view(ws: Workspace, session: SessionState, family: str, names: list[str],
                values: list[Any], mat: str) -> FamilyView:
    """Everything the tab shows for the fields (FamilyError / MaterialError: the fields break
    a rule; shown as one line)."""
    params = read_values(family, names, values)
    beam = ws.engine(session.vehicle).template.beam_template()
    sec = section_of(family, params, mat, beam)
    m = metrics_of(ws, session, sec, params)
    text = ", ".join(f"{k} {v:g}" for k, v in params.items())
    return FamilyView(family_section_figure(sec), family_beam_figure(sec),
                      properties_table(sec), metrics_table(m),
                      f"{family} in {mat}: {text}: the family's rules are met{box_note(sec)}")

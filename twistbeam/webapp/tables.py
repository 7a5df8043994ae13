"""Tables of the app as Dash HTML: responses against the baseline, picks A/B/C, FE vs model.

Rows take their label and unit from the metric registry (`twistbeam.metrics`), so a new metric
appears with its own label; `FIRST` only orders the rows."""

from __future__ import annotations

import html as html_text
import math
from collections.abc import Mapping, Sequence
from typing import Any

from dash import dcc, html

from twistbeam.metrics import METRICS, STRESS_CASES
from twistbeam.optimise.constraints import ResolvedConstraint

#: the metrics shown first, in this order; the others follow in the order of the responses
FIRST: tuple[str, ...] = (
    "beam_mass_kg", "bump_toe_deg", "rebound_toe_deg", "bump_camber_deg", "rebound_camber_deg",
    "roll_stiffness_Nm_per_deg", "lateral_steer_deg_per_kN", "lateral_camber_deg_per_kN",
    "lateral_opposite_toe_deg_per_kN", "lateral_opposite_camber_deg_per_kN", "bump_toe_end_deg",
    "rebound_toe_end_deg", "bump_camber_end_deg", "rebound_camber_end_deg", "stress_peak_MPa",
    "stress_amplitude_MPa",
    *(f"stress_{case}_{what}" for case in STRESS_CASES
      for what in ("peak_MPa", "amplitude_MPa", "peak_from_centre_mm")),
    "fatigue_damage", "weld_hotspot_MPa", "fatigue_life_km", "fatigue_life_blocks",
    "fatigue_iiw_hotspot",
)
#: metrics not shown (duplicates of the rows above)
HIDDEN = {"bump_toe_mean_deg", "bump_camber_mean_deg", "rebound_toe_mean_deg",
          "rebound_camber_mean_deg"}


def _row(name: str) -> tuple[str, str, str]:
    """(name, label, unit) from the registry (`twistbeam.metrics`); an undeclared value
    under its own name."""
    m = METRICS.get(name)
    return (name, m.label, m.unit) if m is not None else (name, name, "")


def _is_position(name: str) -> bool:
    m = METRICS.get(name)
    return m is not None and m.position


def fmt(v: float | None, nd: int = 4) -> str:
    if v is None or not math.isfinite(v):
        return "-"
    return f"{v:.{nd}g}"


def change(v: float, vb: float) -> tuple[str, str]:
    """Absolute and relative change against the baseline, as text."""
    d = v - vb
    if abs(d) <= 1e-12 * max(1.0, abs(vb)):  # round-off, not a change
        d = 0.0
    rel = f"{100.0 * d / abs(vb):+.1f} %" if abs(vb) > 1e-12 else "-"
    return f"{d:+.3g}", rel


def response_rows(resp: Mapping[str, float]) -> list[tuple[str, str, str]]:
    first = [n for n in FIRST if n in resp]
    known = set(first) | HIDDEN
    return [_row(n) for n in first] + [_row(k) for k in resp if k not in known]


def responses_table(resp: Mapping[str, float], base: Mapping[str, float],
                    table_id: str = "responses-table",
                    constraints: Sequence[ResolvedConstraint] = ()) -> html.Table:
    """Design vs baseline with the change; with constraints (the Optimise tab's, resolved on
    this baseline) also each constrained response's bound and margin (bound minus response,
    >= 0 met). A cell per value, ids for tests."""
    cols = ["response", "unit", "design", "baseline", "change", "change %"]
    if constraints:
        cols += ["constraint", "margin"]
    head = html.Tr([html.Th(h) for h in cols])
    body = []
    for key, label, unit in response_rows(resp):
        v, vb = resp[key], base.get(key, math.nan)
        d, rel = change(v, vb) if math.isfinite(vb) else ("-", "-")
        if _is_position(key):
            rel = "-"  # a relative change of a position means nothing
        cells = [html.Td(label), html.Td(unit),
                 html.Td(fmt(v), id=f"resp-{key}", className="num"),
                 html.Td(fmt(vb), className="num"), html.Td(d, className="num"),
                 html.Td(rel, className="num")]
        if constraints:
            mine = [c for c in constraints if c.response == key]
            bounds = "; ".join(_bound_text(c) for c in mine)
            m = min((c.margin(resp) for c in mine), default=None)
            cls = "num " + ("" if m is None else "bad" if m < 0 else "good")
            cells += [html.Td(bounds, className="num"),
                      html.Td(fmt(m), id=f"margin-{key}", className=cls) if mine
                      else html.Td("", className="num")]
        body.append(html.Tr(cells))
    return html.Table([html.Thead(head), html.Tbody(body)], id=table_id, className="grid")


#: Dash property -> HTML attribute of the elements `as_html` writes
_ATTRS = {"id": "id", "className": "class", "colSpan": "colspan", "title": "title"}


def as_html(c: Any) -> str:
    """The HTML of a tree of Dash `html` components (their tag, id, class and text only)."""
    if c is None:
        return ""
    if isinstance(c, str | int | float):
        return html_text.escape(str(c))
    if isinstance(c, list | tuple):
        return "".join(as_html(x) for x in c)
    tag = type(c).__name__.lower()
    attrs = "".join(f' {a}="{html_text.escape(str(getattr(c, k)))}"'
                    for k, a in _ATTRS.items() if getattr(c, k, None) is not None)
    return f"<{tag}{attrs}>{as_html(getattr(c, 'children', None))}</{tag}>"


def responses_view(resp: Mapping[str, float], base: Mapping[str, float],
                   constraints: Sequence[ResolvedConstraint] = ()) -> dcc.Markdown:
    """`responses_table` as one component (its HTML in a `dcc.Markdown`): the page holds one
    component where the table's cells were ~250, and Dash's renderer checks every component
    of the page on each update it applies (docs/webapp.md, "What a change redraws")."""
    return dcc.Markdown(as_html(responses_table(resp, base, constraints=constraints)),
                        dangerously_allow_html=True, className="responses-md")


def _bound_text(c: ResolvedConstraint) -> str:
    """'<= 243.1' / '>= 1.2' / '1.2 .. 2.4', '(baseline)' when a bound came from it."""
    if c.lower is not None and c.upper is not None:
        text = f"{c.lower:.4g} .. {c.upper:.4g}"
    elif c.upper is not None:
        text = f"<= {c.upper:.4g}"
    else:
        text = f">= {c.lower:.4g}"
    return text + (" (baseline)" if "baseline" in c.source else "")


def picks_table(rows: Sequence[Mapping], variables: Sequence[Mapping],
                constraints: Sequence[Mapping] = ()) -> html.Table:
    """Baseline and picks A, B, C: mass, f2, their changes, the margin of every constraint
    (bound minus response in the response's unit, >= 0 met) and the free variables of the
    run (`DesignVectorSpace.describe` rows) in their units."""
    head = html.Tr([html.Th(h) for h in (
        "design", "meaning", "mass [kg]", "mass change", "f2 [-]", "f2 change",
        *(f"margin {c['label']}" for c in constraints),
        *(["constraints"] if constraints else []),
        *(f"{v['name']} [{v['unit']}]" for v in variables))])
    body = []
    for r in rows:
        margins = r.get("constraint_margins", {})
        ok = r.get("satisfies_constraints", True)
        values = {**{f"{k}": v for k, v in r.get("layout", {}).items()},
                  **{k.removesuffix("_mm"): v for k, v in r.items()
                     if k.endswith("_mm") and isinstance(v, int | float)}}
        body.append(html.Tr([
            html.Td(r["design"]), html.Td(r.get("meaning", "")),
            html.Td(fmt(r["f1_mass_kg"])), html.Td(f"{r['mass_change_pct']:+.1f} %"),
            html.Td(fmt(r["f2_deviation"])), html.Td(f"{r['f2_change']:+.3f}"),
            *(html.Td(fmt(margins.get(c["label"])),
                      className="num " + ("bad" if (margins.get(c["label"]) or 0.0) < 0
                                          else "good")) for c in constraints),
            *([html.Td("met" if ok else "violated", className="good" if ok else "bad")]
              if constraints else []),
            *(html.Td(fmt(values.get(v["name"]), 5)) for v in variables)]))
    return html.Table([html.Thead(head), html.Tbody(body)], id="picks-table", className="grid")


def compare_table(fe: Mapping[str, float], model: Mapping[str, float],
                  model_name: str, note: str | None = None) -> html.Table:
    """FE-identified beam vs the beam model, per response, with the model's error; `note`:
    whether the FE mesh resolves stress (a last row; unresolved stresses are not in `fe`)."""
    head = html.Tr([html.Th(h) for h in ("response", "unit", "FE-identified", model_name,
                                          "model - FE", "rel.")])
    body = []
    for key, label, unit in response_rows(fe):
        a, b = fe[key], model.get(key, math.nan)
        d, rel = change(b, a) if math.isfinite(b) else ("-", "-")
        if _is_position(key):
            rel = "-"
        body.append(html.Tr([html.Td(label), html.Td(unit), html.Td(fmt(a), className="num"),
                             html.Td(fmt(b), className="num"), html.Td(d, className="num"),
                             html.Td(rel, className="num")]))
    if note:
        body.append(html.Tr([html.Td("stress: " + note, colSpan=6, className="note")]))
    return html.Table([html.Thead(head), html.Tbody(body)], id="verify-table", className="grid")

"""The Design tab as plain functions: which design the fields ask for, its evaluation on the
session's engine and the figures, tables and message shown for it, and the exports."""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from dash import Patch

from twistbeam.design import Design
from twistbeam.errors import TwistbeamError
from twistbeam.optimise.constraints import ResolvedConstraint
from twistbeam.suspension.layout import Layout, layout_of
from twistbeam.webapp import figures, tables
from twistbeam.webapp.engine import DesignEngine
from twistbeam.webapp.exports import ExportFile, export, rig_report
from twistbeam.webapp.figures import Figure
from twistbeam.webapp.session import SessionState, Workspace
from twistbeam.webapp.shapes import exaggerate, suspension_shape
from twistbeam.webapp.variables import VariableSpec, design_from_display, display_values

#: what made the design view recompute (the Dash trigger, reduced to its kind)
Trigger = str  # 'input', 'slider', 'load', 'baseline', 'stroke', 'vehicle', ''


@dataclass(frozen=True)
class CurrentDesign:
    """The design on screen (the page's ``current-design`` store): SI variables and the
    layout applied to the vehicle (a Pareto point's; None: the vehicle's own)."""

    design_m: tuple[float, ...]
    layout: Layout | None = None

    @classmethod
    def of(cls, data: object) -> CurrentDesign | None:
        if not isinstance(data, dict) or "design_m" not in data:
            return None
        lay = data.get("layout")
        return cls(tuple(float(x) for x in data["design_m"]),
                   Layout(**lay) if isinstance(lay, dict) and lay else None)

    def store(self) -> dict[str, Any]:
        return {"design_m": list(self.design_m),
                "layout": self.layout.given() if self.layout is not None else None}

    @property
    def design(self) -> Design:
        return Design(*self.design_m)


@dataclass(frozen=True)
class Choice:
    """The design asked for and what the fields should show afterwards (None: unchanged)."""

    design: Design
    layout: Layout | None
    sliders: list[float] | None = None
    inputs: list[str] | None = None


def fmt_inputs(vals: Sequence[float], specs: Sequence[VariableSpec]) -> list[str]:
    return [f"{v:.{max(2, s.decimals)}f}" for v, s in zip(vals, specs, strict=True)]


def same_as_current(slider_vals: Sequence[object], current: CurrentDesign | None,
                    specs: Sequence[VariableSpec]) -> bool:
    """The sliders show the current design to within half a step (a slider snapping a
    loaded or typed value to its step reports it back: keep the exact design)."""
    if current is None or any(not isinstance(v, int | float) for v in slider_vals):
        return False
    shown = display_values(current.design, specs)
    return all(abs(float(a) - b) <= 0.5 * s.step + 1e-9  # type: ignore[arg-type]
               for a, b, s in zip(slider_vals, shown, specs, strict=True))


def choose(trigger: Trigger, specs: Sequence[VariableSpec], engine: DesignEngine,
           slider_vals: Sequence[object], input_vals: Sequence[object],
           loaded: Mapping[str, Any] | None, current: CurrentDesign | None) -> Choice | None:
    """The design the trigger asks for (None: nothing to recompute); `DesignError` naming
    the variable, value and rule of a bad one."""
    layout = current.layout if current is not None else None
    if trigger == "input":
        d = design_from_display(list(input_vals), engine.space, specs)
        return Choice(d, layout, sliders=display_values(d, specs))
    if trigger == "load" and loaded:
        d = Design.from_mm(*loaded["design_mm"])
        engine.space.check_bounds(d)
        lay = loaded.get("layout")
        vals = display_values(d, specs)
        return Choice(d, Layout(**lay) if lay else None, vals, fmt_inputs(vals, specs))
    if trigger == "baseline":
        d = engine.space.baseline()
        vals = display_values(d, specs)
        return Choice(d, None, vals, fmt_inputs(vals, specs))
    if trigger == "vehicle" and current is not None:
        return Choice(current.design, None)  # another vehicle: its own layout
    if trigger == "stroke" and current is not None:
        return Choice(current.design, layout)
    if trigger == "slider" and same_as_current(slider_vals, current, specs):
        return None
    d = design_from_display(list(slider_vals), engine.space, specs)  # a slider, or page load
    return Choice(d, layout, inputs=fmt_inputs([float(v) for v in slider_vals  # type: ignore[arg-type]
                                               ], specs))


@dataclass(frozen=True)
class DesignView:
    """Everything the Design tab shows of one design (None: leave as it is)."""

    message: str
    section: Figure | None
    suspension: Figure
    kc: Figure
    table: Any
    current: CurrentDesign


def design_message(d: Design, names: Sequence[str], engine: DesignEngine) -> str:
    mm = d.as_mm()
    msg = "design " + ", ".join(f"{n} {mm[n]:.2f}" for n in names) + " mm"
    if engine.layout is not None:
        own = layout_of(engine.vehicle).given()
        msg += "; layout " + ", ".join(f"{n} {v:.4g} (vehicle {own[n]:.4g})" for n, v
                                       in engine.layout.given().items())
    return msg


def section_frame(engine: DesignEngine) -> tuple[list[float], list[float]]:
    """The section plot's fixed frame for the engine's design space (`figures.section_frame`
    of its corners and baseline), computed once per design space."""
    sp = engine.space
    return _frame(tuple(sp.lower.tolist()), tuple(sp.upper.tolist()), sp.baseline())


@functools.lru_cache(maxsize=16)
def _frame(lo: tuple[float, ...], hi: tuple[float, ...], baseline: Design
           ) -> tuple[list[float], list[float]]:
    designs = [baseline]
    for k in range(2 ** len(lo)):
        try:  # a corner of the box may break a rule of the section (then it is not drawn)
            designs.append(Design(*(b if (k >> i) & 1 else a
                                    for i, (a, b) in enumerate(zip(lo, hi, strict=True)))))
        except TwistbeamError:
            continue
    return figures.section_frame(designs)


def design_view(ws: Workspace, session: SessionState, choice: Choice,
                names: Sequence[str], stroke_mm: float, mode: str, scale: float,
                constraints: Sequence[ResolvedConstraint], same_design: bool,
                table_as: Callable[..., Any] = tables.responses_view) -> DesignView:
    """Evaluate the chosen design on the session's vehicle (with its layout) and draw it;
    `same_design`: only the stroke view changed (section and table stay as shown);
    `table_as`: the responses table's form (`tables.responses_view` or `responses_table`)."""
    engine = ws.engine(session.vehicle, choice.layout)
    base = engine.baseline
    d = choice.design
    res = engine.evaluate(d)
    stroke = stroke_mm * 1e-3
    pose = engine.pose(res, stroke, mode)
    ref = suspension_shape(engine.template, d, res.beam)
    shape = exaggerate(suspension_shape(engine.template, d, res.beam, pose), ref, scale)
    h = res.beam.hinges[len(res.beam.hinges) // 2].point
    sus = figures.suspension_figure(
        shape, ref, f"suspension at {mode} stroke {stroke * 1e3:+.0f} mm "
        + ("(true scale)" if scale == 1 else f"(displacements x {scale:g})"))
    kc = figures.kc_figure([("baseline", base.stroke, figures.BASE_COLOUR, "dash"),
                            ("design", res.stroke, figures.DESIGN_COLOUR, "solid")],
                           stroke_mark=stroke)
    sec = None if same_design else figures.section_figure(d, base.design, (h[0], h[2]),
                                                          section_frame(engine))
    table = None if same_design else table_as(res.responses, base.responses,
                                              constraints=list(constraints))
    return DesignView(design_message(d, names, engine), sec, sus, kc, table,
                      CurrentDesign(tuple(d.as_array().tolist()), engine.layout))


def margins_table(ws: Workspace, session: SessionState, current: CurrentDesign,
                  constraints: Sequence[ResolvedConstraint]) -> Any:
    """The responses table of the design on screen with new constraint margins."""
    engine = ws.engine(session.vehicle, current.layout)
    res = engine.evaluate(current.design)
    return tables.responses_view(res.responses, engine.baseline.responses,
                                 constraints=list(constraints))


def export_file(ws: Workspace, session: SessionState, current: CurrentDesign,
                kind: str) -> ExportFile:
    """The export of the design on screen, of the session's vehicle and layout."""
    engine = ws.engine(session.vehicle, current.layout)
    res = engine.evaluate(current.design)
    if kind == "rig":
        return rig_report(engine.rig(res, "design"), name="twistbeam_design")
    return export(kind, res, engine.template, name="twistbeam_design")


def field_of(message: str, names: Sequence[str]) -> str | None:
    """The variable a DesignError message starts with ('T = 9 mm: rule ...')."""
    head = message.split("=", 1)[0].strip()
    return head if head in names else None


#: the traces that depend on the baseline only (`figures`: the dashed baseline outline and
#: curves; the section's frame, the design space's): kept as drawn when only the design
#: changed
BASELINE_TRACES = frozenset({"baseline", "frame"})
#: the layout parts that follow the stroke view (the 3-D view's title, the K&C's stroke mark)
VIEW_LAYOUT = ("title", "shapes")


def drawn_key(fig: Figure, session: SessionState, current: CurrentDesign) -> list[Any]:
    """What a figure's baseline traces and trace order depend on: the session's vehicle,
    the layout applied, the trace names (kept in the ``current-design`` store)."""
    return [session.vehicle, current.store()["layout"], [t.get("name") for t in fig["data"]]]


def shows_first_view(current_data: object, session: SessionState,
                     slider_vals: Sequence[object], specs: Sequence[VariableSpec]) -> bool:
    """The page shows the view its layout was sent with (`pages.first_view`) and it is the
    one this session and these sliders ask for: the session's vehicle and no layout are the
    ones it was drawn with, the sliders at its design (else, e.g. a reloaded tab whose
    session holds another vehicle, the callback draws the session's own)."""
    if not isinstance(current_data, dict):
        return False
    current = CurrentDesign.of(current_data)
    drawn = current_data.get("drawn") or {}
    key = drawn.get("section")
    return (current is not None and current.layout is None and isinstance(key, list)
            and bool(key) and key[0] == session.vehicle
            and same_as_current(slider_vals, current, specs))


def figure_update(fig: Figure, key: list[Any], drawn: object) -> Figure | Patch:
    """`fig` as a Dash `Patch` of what a design change changes (the coordinates of every
    trace but the baseline's, the stroke view's layout parts) when the figure on screen was
    drawn with the same `key` (`drawn_key`); else the whole figure. Less to encode, send and
    merge: Plotly redraws the merged figure as it would the whole one."""
    if drawn != key:
        return fig
    p = Patch()
    for i, tr in enumerate(fig["data"]):
        if tr.get("name") in BASELINE_TRACES:
            continue
        for k in ("x", "y", "z"):
            if k in tr:
                p["data"][i][k] = tr[k]
    for k in VIEW_LAYOUT:
        if k in fig["layout"]:
            p["layout"][k] = fig["layout"][k]
    return p

"""The Dash page: Design, Optimise and Verify tabs. Component ids are the contract with
`callbacks` and the browser tests (tests/test_webapp.py)."""

from __future__ import annotations

from collections.abc import Sequence

from dash import dcc, html

from twistbeam.optimise.cases import SHIPPED_CASES
from twistbeam.webapp.variables import VariableSpec

STROKE_MAX_MM = 40.0
TABS = (("design", "Design"), ("optimise", "Optimise"), ("verify", "Verify"))


def _variable_card(s: VariableSpec) -> html.Div:
    fmt = f"{{:.{s.decimals}f}}"
    return html.Div(className="var", children=[
        html.Div(className="var-head", children=[
            html.Span(f"{s.label}", className="var-label"),
            html.Span(f" {s.name} [{s.unit}]", className="var-name"),
        ]),
        html.Div(className="var-row", children=[
            html.Div(className="var-slider", children=dcc.Slider(
                id={"type": "var-slider", "name": s.name}, min=s.lower, max=s.upper,
                step=s.step, value=s.baseline, allow_direct_input=False, updatemode="mouseup",
                marks={s.lower: fmt.format(s.lower), s.upper: fmt.format(s.upper)},
                tooltip={"placement": "bottom", "always_visible": False})),
            dcc.Input(id={"type": "var-input", "name": s.name}, type="text",
                      value=f"{s.baseline:.{max(2, s.decimals)}f}", debounce=True,
                      className="var-input", autoComplete="off"),
        ]),
        html.Div(f"bounds {fmt.format(s.lower)} .. {fmt.format(s.upper)} {s.unit}",
                 className="var-bounds"),
    ])


def design_tab(specs: Sequence[VariableSpec], model_name: str, vehicle: str) -> html.Div:
    controls = html.Div(className="controls", children=[
        html.H3("section variables"),
        *[_variable_card(s) for s in specs],
        html.Div(id="design-message", className="message", role="alert"),
        html.Button("back to baseline", id="baseline-button", className="button"),
        html.H3("stroke of the 3-D view"),
        dcc.RadioItems(id="stroke-mode", value="opposite", inline=True,
                       options=[{"label": " opposite (roll)", "value": "opposite"},
                                {"label": " parallel (bounce)", "value": "parallel"}]),
        dcc.Slider(id="stroke-slider", min=-STROKE_MAX_MM, max=STROKE_MAX_MM, step=2,
                   value=STROKE_MAX_MM, allow_direct_input=False,
                   marks={v: f"{v:+.0f}" for v in (-40, -20, 0, 20, 40)}),
        html.Div("left wheel stroke [mm]", className="var-bounds"),
        dcc.RadioItems(id="stroke-scale", value=1, inline=True,
                       options=[{"label": " true scale", "value": 1},
                                {"label": " displacements x 5", "value": 5},
                                {"label": " x 10", "value": 10}]),
        html.H3("export the current design"),
        html.Div(className="buttons", children=[
            html.Button("design file", id="export-design", className="button"),
            html.Button("LumpedBeam JSON", id="export-beam", className="button"),
            html.Button("ADAMS .adm", id="export-adm", className="button"),
            html.Button("K&C CSV", id="export-kc", className="button"),
        ]),
        dcc.Download(id="download"),
        html.H3("vehicle"),
        html.Div(vehicle, id="vehicle-info", className="small-label"),
        dcc.Upload(id="vehicle-upload", className="upload", multiple=True,
                   children=html.Div(["load a vehicle file (.json / .toml), or a hardpoint "
                                      "table (.csv) with its properties (.toml)"])),
        html.Div(id="vehicle-message", className="message", role="alert"),
        html.Div(f"beam model: {model_name}", className="model-name", id="model-name"),
    ])
    views = html.Div(className="views", children=[
        dcc.Graph(id="section-graph", className="panel small", config={"displaylogo": False}),
        dcc.Graph(id="suspension-graph", className="panel small",
                  config={"displaylogo": False}),
        dcc.Graph(id="kc-graph", className="panel wide", config={"displaylogo": False}),
        html.Div(className="panel wide", children=[
            html.H3("responses (opposite stroke +-40 mm, lateral 1 kN)"),
            html.Div(id="responses"),
        ]),
    ])
    return html.Div(id="page-design", className="design", children=[controls, views])


def _job_controls(prefix: str, run_label: str) -> list:
    return [
        html.Div(className="buttons", children=[
            html.Button(run_label, id=f"{prefix}-run", className="button primary"),
            html.Button("cancel", id=f"{prefix}-cancel", className="button"),
        ]),
        html.Div(className="progress-outer", children=html.Div(
            id=f"{prefix}-bar", className="progress-inner", style={"width": "0%"})),
        html.Div(id=f"{prefix}-status", className="status", role="status"),
        html.Label("earlier runs (kept in results/app/jobs)", className="small-label"),
        dcc.Dropdown(id=f"{prefix}-job", clearable=False, placeholder="no run yet"),
        dcc.Interval(id=f"{prefix}-poll", interval=500, disabled=True),
    ]


def optimise_tab() -> html.Div:
    controls = html.Div(className="controls", children=[
        html.H3("NSGA-II on the shipped surrogate"),
        html.Label("case study", className="small-label"),
        dcc.Dropdown(id="opt-case", value="lightweight", clearable=False,
                     options=[{"label": c, "value": c} for c in SHIPPED_CASES]),
        # no min/max on the inputs: the browser would send an out-of-range value as empty;
        # the job parameters' own rules name the field and the bound instead
        html.Label("population", className="small-label"),
        dcc.Input(id="opt-pop", type="number", value=24, step=1,
                  className="num-input"),
        html.Label("generations", className="small-label"),
        dcc.Input(id="opt-gen", type="number", value=10, step=1,
                  className="num-input"),
        html.Label("seed", className="small-label"),
        dcc.Input(id="opt-seed", type="number", value=1, step=1, className="num-input"),
        *_job_controls("opt", "run optimisation"),
        html.Div(id="opt-message", className="message", role="alert"),
    ])
    views = html.Div(className="views", children=[
        dcc.Graph(id="pareto-graph", className="panel wide tall",
                  config={"displaylogo": False}),
        html.Div(className="panel wide", children=[
            html.H3("picks (click any point of the plot to load it in the Design tab)"),
            html.Div(id="picks"),
        ]),
    ])
    return html.Div(id="page-optimise", className="design hidden",
                    children=[controls, views])


def verify_tab() -> html.Div:
    controls = html.Div(className="controls", children=[
        html.H3("FE check of the current design"),
        html.P("Runs the five nonlinear shell FE virtual tests of the design in the Design "
               "tab, identifies its lumped model and compares its K&C with the beam model's.",
               className="small-label"),
        dcc.RadioItems(id="verify-level", value="coarse",
                       options=[{"label": " coarse mesh, 12 links (about a minute)",
                                 "value": "coarse"},
                                {"label": " the surrogate's own FE settings (minutes)",
                                 "value": "standard"}]),
        html.Div(id="verify-design", className="small-label"),
        *_job_controls("verify", "run FE verification"),
        html.Div(id="verify-message", className="message", role="alert"),
    ])
    views = html.Div(className="views", children=[
        dcc.Graph(id="verify-graph", className="panel wide", config={"displaylogo": False}),
        html.Div(className="panel wide", children=[html.H3("FE-identified vs beam model"),
                                                   html.Div(id="verify-compare")]),
    ])
    return html.Div(id="page-verify", className="design hidden", children=[controls, views])


def page(specs: Sequence[VariableSpec], model_name: str, vehicle: str) -> html.Div:
    return html.Div(className="page", children=[
        html.Div(className="header", children=[
            html.Span("twistbeam", className="brand"),
            html.Span(" torsion-beam rear suspension design", className="subtitle"),
        ]),
        dcc.Store(id="current-design"),  # {"design_m": [...], "name": str}
        dcc.Store(id="load-design"),  # {"u": [...]} set by a click on the Pareto plot
        # the tabs only switch which page is shown: every page stays mounted, so callbacks
        # reach its components and plots keep their state while hidden
        dcc.Tabs(id="tabs", value="design", children=[
            dcc.Tab(label=label, value=value, id=f"tab-{value}")
            for value, label in TABS]),
        design_tab(specs, model_name, vehicle), optimise_tab(), verify_tab(),
    ])

"""Plotly figures of the app. Inputs are library objects; lengths on screen in mm, angles in
deg. Every figure keeps `uirevision` so that a redraw keeps the user's zoom and 3-D camera."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from twistbeam.design import Design
from twistbeam.section import Section
from twistbeam.suspension.kc import StrokeResult
from twistbeam.webapp.shapes import SuspensionShape

DESIGN_COLOUR = "#1f77b4"
BASE_COLOUR = "#9a9a9a"
FE_COLOUR = "#d62728"
MARGIN = {"l": 50, "r": 10, "t": 40, "b": 40}


def section_figure(design: Design, baseline: Design | None = None,
                   hinge_xz: tuple[float, float] | None = None) -> go.Figure:
    """The wall outline [mm] with centroid (exact polygon integrals) and shear centre (thin-
    walled theory), the baseline outline dashed, and the surrogate beam's hinge axis."""
    from twistbeam.surrogate.reference import polygon_geometry, thin_walled_shear_centre

    fig = go.Figure()
    if baseline is not None:
        pb = Section(baseline).wall_polygon() * 1e3
        fig.add_trace(go.Scatter(x=np.append(pb[:, 0], pb[0, 0]), y=np.append(pb[:, 1], pb[0, 1]),
                                 mode="lines", name="baseline", hoverinfo="skip",
                                 line={"color": BASE_COLOUR, "dash": "dash", "width": 1}))
    sec = Section(design)
    p = sec.wall_polygon() * 1e3
    fig.add_trace(go.Scatter(x=np.append(p[:, 0], p[0, 0]), y=np.append(p[:, 1], p[0, 1]),
                             fill="toself", mode="lines", name="section", hoverinfo="skip",
                             line={"color": DESIGN_COLOUR, "width": 1.5},
                             fillcolor="rgba(31,119,180,0.35)"))
    c = polygon_geometry(sec).centroid
    s = thin_walled_shear_centre(sec)
    fig.add_trace(go.Scatter(x=[c[0] * 1e3], y=[c[1] * 1e3], mode="markers", name="centroid",
                             marker={"symbol": "circle-cross-open", "size": 12,
                                     "color": "black"},
                             hovertemplate="centroid x %{x:.2f} mm, z %{y:.2f} mm"))
    fig.add_trace(go.Scatter(x=[s[0] * 1e3], y=[s[1] * 1e3], mode="markers",
                             name="shear centre", marker={"symbol": "x", "size": 11,
                                                          "color": FE_COLOUR},
                             hovertemplate="shear centre x %{x:.2f} mm, z %{y:.2f} mm"))
    if hinge_xz is not None:
        fig.add_trace(go.Scatter(x=[hinge_xz[0] * 1e3], y=[hinge_xz[1] * 1e3], mode="markers",
                                 name="hinge axis (beam model)",
                                 marker={"symbol": "diamond-open", "size": 9, "color": "#2ca02c"},
                                 hovertemplate="hinge axis x %{x:.2f} mm, z %{y:.2f} mm"))
    fig.update_layout(title={"text": "section (x forward, z up)", "x": 0.02}, margin=MARGIN,
                      xaxis={"title": "x [mm]", "zeroline": False},
                      yaxis={"title": "z [mm]", "scaleanchor": "x", "scaleratio": 1,
                             "zeroline": False},
                      legend={"orientation": "h", "y": -0.18, "font": {"size": 10}},
                      uirevision="section", template="plotly_white")
    return fig


GROUP_STYLE = {
    "beam": {"color": DESIGN_COLOUR, "width": 4},
    "arm": {"color": "#444444", "width": 7},
    "bushing": {"color": "#ff7f0e", "width": 10},
    "spring": {"color": "#2ca02c", "width": 6},
    "wheel": {"color": "#333333", "width": 3},
}


def _lines_trace(shape: SuspensionShape, groups: Sequence[str], name: str, style: dict,
                 opacity: float = 1.0) -> go.Scatter3d:
    xs: list[float | None] = []
    ys: list[float | None] = []
    zs: list[float | None] = []
    for ln in shape.lines:
        if ln.group in groups:
            xs += [*ln.points[:, 0].tolist(), None]
            ys += [*ln.points[:, 1].tolist(), None]
            zs += [*ln.points[:, 2].tolist(), None]
    return go.Scatter3d(x=xs, y=ys, z=zs, mode="lines", name=name, line=style,
                        opacity=opacity, hoverinfo="skip")


def suspension_figure(deformed: SuspensionShape, reference: SuspensionShape | None,
                      title: str) -> go.Figure:
    """3-D view: every part in its solved pose, the design position in light grey."""
    fig = go.Figure()
    if reference is not None:
        fig.add_trace(_lines_trace(reference, tuple(GROUP_STYLE), "design position",
                                   {"color": "#c8c8c8", "width": 2}))
    for group, style in GROUP_STYLE.items():
        fig.add_trace(_lines_trace(deformed, (group,), group, style))
    symbols = {"bushing": "diamond", "spring mount": "square", "wheel centre": "circle"}
    for name, pts in deformed.markers.items():
        fig.add_trace(go.Scatter3d(x=pts[:, 0], y=pts[:, 1], z=pts[:, 2], mode="markers",
                                   name=name, marker={"size": 4, "symbol": symbols.get(name,
                                                                                       "circle")},
                                   hovertemplate=name + " (%{x:.0f}, %{y:.0f}, %{z:.0f}) mm"))
    fig.update_layout(
        title={"text": title, "x": 0.02}, margin={"l": 0, "r": 0, "t": 40, "b": 0},
        scene={"aspectmode": "data", "xaxis": {"title": "x [mm]"},
               "yaxis": {"title": "y [mm]"}, "zaxis": {"title": "z [mm]"},
               "camera": {"eye": {"x": -1.25, "y": 1.05, "z": 0.75}}},
        legend={"font": {"size": 10}, "y": 0.5}, uirevision="suspension",
        template="plotly_white")
    return fig


CURVES = (
    ("toe", "toe [deg]", 180.0 / math.pi),
    ("camber", "camber [deg]", 180.0 / math.pi),
    ("spindle_x", "spindle x [mm]", 1e3),
)


def kc_figure(curves: Sequence[tuple[str, StrokeResult, str, str]],
              stroke_mark: float | None = None) -> go.Figure:
    """Opposite-stroke K&C of the left wheel: toe, camber, spindle x vs stroke and the roll
    moment vs roll angle; `curves`: (name, result, colour, dash) each."""
    fig = make_subplots(rows=2, cols=2, horizontal_spacing=0.12, vertical_spacing=0.16,
                        subplot_titles=("toe, left wheel", "camber, left wheel",
                                        "spindle x, left wheel", "roll moment"))
    cells = ((1, 1), (1, 2), (2, 1))
    for k, (name, res, colour, dash) in enumerate(curves):
        s = res.stroke * 1e3
        w = res.wheels["left"]
        for (attr, label, scale), (r, c) in zip(CURVES, cells, strict=True):
            fig.add_trace(go.Scatter(x=s, y=getattr(w, attr) * scale, name=name,
                                     legendgroup=name, showlegend=(attr == "toe"),
                                     line={"color": colour, "dash": dash, "width": 2},
                                     hovertemplate=f"{name}: %{{y:.4g}} at %{{x:.0f}} mm"),
                          row=r, col=c)
            fig.update_yaxes(title_text=label, row=r, col=c)
        fig.add_trace(go.Scatter(x=np.degrees(res.roll_angle()), y=res.roll_moment(),
                                 name=name, legendgroup=name, showlegend=False,
                                 line={"color": colour, "dash": dash, "width": 2},
                                 hovertemplate=f"{name}: %{{y:.0f}} N m at %{{x:.2f}} deg"),
                      row=2, col=2)
        del k
    for r, c in cells:
        fig.update_xaxes(title_text="left wheel stroke [mm]", row=r, col=c)
        if stroke_mark is not None:
            fig.add_vline(x=stroke_mark * 1e3, line={"color": "#bbbbbb", "width": 1},
                          row=r, col=c)
    fig.update_xaxes(title_text="roll angle [deg]", row=2, col=2)
    fig.update_yaxes(title_text="M [N m]", row=2, col=2)
    fig.update_layout(margin={"l": 60, "r": 10, "t": 40, "b": 50}, uirevision="kc",
                      legend={"orientation": "h", "y": 1.12, "x": 0.0},
                      template="plotly_white", font={"size": 11})
    return fig


def pareto_figure(population: Sequence[dict], front: Sequence[int], picks: dict[str, int],
                  baseline: dict | None, title: str) -> go.Figure:
    """f1 (mass) vs f2 (deviation) of the population; the non-dominated set joined; A/B/C
    and the baseline labelled. Every point carries its normalised design in customdata."""
    fig = go.Figure()
    feas = [i for i, e in enumerate(population) if e.get("feasible", True)]
    fr = set(front)
    other = [i for i in feas if i not in fr]
    if other:
        fig.add_trace(go.Scatter(
            x=[population[i]["f1"] for i in other], y=[population[i]["f2"] for i in other],
            mode="markers", name="population", customdata=[population[i]["u"] for i in other],
            marker={"color": "#aec7e8", "size": 8},
            hovertemplate="mass %{x:.3f} kg, f2 %{y:.4f}<extra>click to load</extra>"))
    if front:
        fig.add_trace(go.Scatter(
            x=[population[i]["f1"] for i in front], y=[population[i]["f2"] for i in front],
            mode="lines+markers", name="non-dominated", customdata=[population[i]["u"]
                                                                    for i in front],
            marker={"color": DESIGN_COLOUR, "size": 10}, line={"width": 1},
            hovertemplate="mass %{x:.3f} kg, f2 %{y:.4f}<extra>click to load</extra>"))
    if picks:
        labels = list(picks)
        fig.add_trace(go.Scatter(
            x=[population[picks[k]]["f1"] for k in labels],
            y=[population[picks[k]]["f2"] for k in labels], mode="markers+text",
            text=labels, textposition="top right", name="picks A/B/C",
            customdata=[population[picks[k]]["u"] for k in labels],
            marker={"color": FE_COLOUR, "size": 13, "symbol": "star"},
            hovertemplate="%{text}: mass %{x:.3f} kg, f2 %{y:.4f}<extra>click to load</extra>"))
    if baseline is not None:
        fig.add_trace(go.Scatter(x=[baseline["f1"]], y=[baseline["f2"]], mode="markers+text",
                                 text=["baseline"], textposition="bottom right",
                                 name="baseline", customdata=[baseline["u"]],
                                 marker={"color": "black", "size": 11, "symbol": "x"}))
    fig.update_layout(title={"text": title, "x": 0.02}, margin=MARGIN,
                      xaxis={"title": "f1 = beam mass [kg]"},
                      yaxis={"title": "f2 = weighted K&C deviation [-]"},
                      clickmode="event", uirevision="pareto", template="plotly_white",
                      legend={"orientation": "h", "y": -0.2})
    return fig


def empty_figure(text: str) -> go.Figure:
    fig = go.Figure()
    fig.add_annotation(text=text, showarrow=False, x=0.5, y=0.5, xref="paper", yref="paper",
                       font={"size": 13, "color": "#777"})
    fig.update_layout(xaxis={"visible": False}, yaxis={"visible": False}, margin=MARGIN,
                      template="plotly_white")
    return fig


VERIFY_CURVES = (("toe_deg", "toe [deg]"), ("camber_deg", "camber [deg]"),
                 ("spindle_x_mm", "spindle x [mm]"))


def verify_figure(fe: dict, model: dict, model_name: str) -> go.Figure:
    """FE-identified beam vs the beam model: opposite-stroke curves (left wheel) and roll
    moment; `fe`, `model`: curve dicts of the verification job (mm, deg, N m)."""
    fig = make_subplots(rows=2, cols=2, horizontal_spacing=0.12, vertical_spacing=0.16,
                        subplot_titles=("toe, left wheel", "camber, left wheel",
                                        "spindle x, left wheel", "roll moment"))
    cells = ((1, 1), (1, 2), (2, 1))
    for name, cur, colour, dash in (("FE-identified", fe, FE_COLOUR, "solid"),
                                    (model_name, model, DESIGN_COLOUR, "dash")):
        for (key, label), (r, c) in zip(VERIFY_CURVES, cells, strict=True):
            fig.add_trace(go.Scatter(x=cur["stroke_mm"], y=cur[key], name=name,
                                     legendgroup=name, showlegend=(key == "toe_deg"),
                                     line={"color": colour, "dash": dash, "width": 2}),
                          row=r, col=c)
            fig.update_yaxes(title_text=label, row=r, col=c)
            fig.update_xaxes(title_text="left wheel stroke [mm]", row=r, col=c)
        fig.add_trace(go.Scatter(x=cur["roll_angle_deg"], y=cur["roll_moment_Nm"], name=name,
                                 legendgroup=name, showlegend=False,
                                 line={"color": colour, "dash": dash, "width": 2}),
                      row=2, col=2)
    fig.update_xaxes(title_text="roll angle [deg]", row=2, col=2)
    fig.update_yaxes(title_text="M [N m]", row=2, col=2)
    fig.update_layout(margin={"l": 60, "r": 10, "t": 40, "b": 50}, template="plotly_white",
                      legend={"orientation": "h", "y": 1.12}, font={"size": 11})
    return fig

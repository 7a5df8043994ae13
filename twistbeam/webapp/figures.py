"""Plotly figures of the app, as plain figure dicts (the JSON Plotly draws): building them
with `plotly.graph_objects` validates every property and costs 10-20x more than the whole
K&C evaluation, which matters for a live update. Inputs are library objects; lengths on
screen in mm, angles in deg. Every figure keeps `uirevision` so that a redraw keeps the
user's zoom and 3-D camera."""

from __future__ import annotations

import math
import textwrap
from collections.abc import Sequence
from typing import Any

import numpy as np

from twistbeam.design import VARIABLES, Design
from twistbeam.section import Section
from twistbeam.surrogate.closed_form import polygon_geometry, thin_walled_shear_centre
from twistbeam.suspension.kc import StrokeResult
from twistbeam.webapp.shapes import SuspensionShape

Figure = dict[str, Any]

DESIGN_COLOUR = "#1f77b4"
BASE_COLOUR = "#9a9a9a"
FE_COLOUR = "#d62728"
MARGIN = {"l": 55, "r": 10, "t": 40, "b": 40}
GRID = "#e5e5e5"
BASE_LAYOUT: dict[str, Any] = {"paper_bgcolor": "white", "plot_bgcolor": "white",
                               "font": {"size": 11}, "hovermode": "closest"}


def _axis(title: str, **kw: Any) -> dict[str, Any]:
    return {"title": {"text": title}, "gridcolor": GRID, "zeroline": False, **kw}


def _closed(p: np.ndarray) -> tuple[list[float], list[float]]:
    return np.append(p[:, 0], p[0, 0]).tolist(), np.append(p[:, 1], p[0, 1]).tolist()


#: padding of an axis range fitted to the data: a fraction of the data's span on each side
#: (Plotly's own autorange pads lines by about as much)
RANGE_PAD = 0.06


def data_range(*arrays: Any, pad: float = RANGE_PAD) -> list[float]:
    """[lo, hi] of the finite values of `arrays`, padded by `pad` of the span each side (a
    flat curve: by `pad` of its magnitude, at least 1e-3): the axis range the live plots are
    drawn with, explicit because an animated update (`LIVE_ANIMATION`) does not autorange."""
    v = np.concatenate([np.asarray(a, float).ravel() for a in arrays])
    v = v[np.isfinite(v)]
    if v.size == 0:
        return [-1.0, 1.0]
    lo, hi = float(v.min()), float(v.max())
    span = hi - lo if hi > lo else max(abs(hi), 1e-3 / pad)
    return [round(lo - pad * span, 9), round(hi + pad * span, 9)]


#: how the Design tab's 2-D plots take a design change: Plotly's `animate` with no redraw
#: and no transition moves the traces' coordinates and the axis ranges in place, where
#: `Plotly.react` with any new data array redraws the whole figure (axes, legend, titles):
#: docs/webapp.md, "What a change redraws". Layout changes other than axis ranges (the K&C
#: stroke mark) are not drawn this way: those changes go through `Plotly.react`.
LIVE_ANIMATION: dict[str, Any] = {"frame": {"duration": 0, "redraw": False},
                                  "transition": {"duration": 0}, "mode": "immediate"}


def section_frame(designs: Sequence[Design]) -> tuple[list[float], list[float]]:
    """Axis ranges [mm] (x, z) that hold the wall outline of every one of `designs` (the
    design space's corners and the baseline: the section plot keeps one frame, so a change
    of size shows as a change against a fixed grid), padded."""
    pts = np.vstack([Section(d).wall_polygon() * 1e3 for d in designs])
    return data_range(pts[:, 0]), data_range(pts[:, 1])


def section_figure(design: Design, baseline: Design | None = None,
                   hinge_xz: tuple[float, float] | None = None,
                   frame: tuple[list[float], list[float]] | None = None) -> Figure:
    """The wall outline [mm] with centroid (exact polygon integrals) and shear centre (thin-
    walled theory), the baseline outline dashed, and the beam model's hinge axis; `frame`:
    `frame`: x and z ranges [mm] the first draw's autorange must hold (`section_frame`: an
    invisible trace at its corners). Not as explicit axis ranges: Plotly widens one range of
    the equal-aspect plot to the plot's shape only when it autoranges or redraws, and a live
    update (`LIVE_ANIMATION`) would set the ranges as given, out of aspect."""
    data: list[dict[str, Any]] = []
    if baseline is not None:
        x, y = _closed(Section(baseline).wall_polygon() * 1e3)
        data.append({"type": "scatter", "x": x, "y": y, "mode": "lines", "name": "baseline",
                     "hoverinfo": "skip",
                     "line": {"color": BASE_COLOUR, "dash": "dash", "width": 1}})
    sec = Section(design)
    x, y = _closed(sec.wall_polygon() * 1e3)
    data.append({"type": "scatter", "x": x, "y": y, "fill": "toself", "mode": "lines",
                 "name": "section", "hoverinfo": "skip",
                 "line": {"color": DESIGN_COLOUR, "width": 1.5},
                 "fillcolor": "rgba(31,119,180,0.35)"})
    c = polygon_geometry(sec).centroid
    s = thin_walled_shear_centre(sec)
    data.append({"type": "scatter", "x": [c[0] * 1e3], "y": [c[1] * 1e3], "mode": "markers",
                 "name": "centroid",
                 "marker": {"symbol": "circle-cross-open", "size": 12, "color": "black"},
                 "hovertemplate": "centroid x %{x:.2f} mm, z %{y:.2f} mm<extra></extra>"})
    data.append({"type": "scatter", "x": [s[0] * 1e3], "y": [s[1] * 1e3], "mode": "markers",
                 "name": "shear centre (thin-walled)",
                 "marker": {"symbol": "x", "size": 11, "color": FE_COLOUR},
                 "hovertemplate": "shear centre x %{x:.2f} mm, z %{y:.2f} mm<extra></extra>"})
    if hinge_xz is not None:
        data.append({"type": "scatter", "x": [hinge_xz[0] * 1e3], "y": [hinge_xz[1] * 1e3],
                     "mode": "markers", "name": "hinge axis (beam model)",
                     "marker": {"symbol": "diamond-open", "size": 9, "color": "#2ca02c"},
                     "hovertemplate": "hinge axis x %{x:.2f} mm, z %{y:.2f} mm<extra></extra>"})
    layout = {**BASE_LAYOUT, "title": {"text": "section (x forward, z up)", "x": 0.02,
                                       "y": 0.98, "yanchor": "top"},
              "margin": {**MARGIN, "t": 75}, "xaxis": _axis("x [mm]"),
              "yaxis": _axis("z [mm]", scaleanchor="x", scaleratio=1),
              # the legend in the top margin, clear of the x-axis title whatever height the
              # equal-aspect plot takes at first render
              "legend": {"orientation": "h", "x": 0.0, "xanchor": "left", "y": 1.02,
                         "yanchor": "bottom", "font": {"size": 10}},
              "uirevision": "section"}
    if frame is not None:
        data.append({"type": "scatter", "x": frame[0], "y": frame[1], "mode": "markers",
                     "name": "frame", "marker": {"opacity": 0}, "hoverinfo": "skip",
                     "showlegend": False})
    return {"data": data, "layout": layout}


#: legend name of each part group's lines (unique among the traces: the markers have theirs)
GROUP_LABEL = {"beam": "beam", "arm": "trailing arms", "bushing": "pivot bushings",
               "spring": "coil springs", "wheel": "wheels"}
#: legend name of each marker set of `SuspensionShape.markers`
MARKER_LABEL = {"bushing": "bushing centres", "spring mount": "spring mounts",
                "wheel centre": "wheel centres"}

GROUP_STYLE = {
    "beam": {"color": DESIGN_COLOUR, "width": 4},
    "arm": {"color": "#444444", "width": 7},
    "bushing": {"color": "#ff7f0e", "width": 10},
    "spring": {"color": "#2ca02c", "width": 6},
    "wheel": {"color": "#333333", "width": 3},
}


def _lines_trace(shape: SuspensionShape, groups: Sequence[str], name: str,
                 style: dict[str, Any]) -> dict[str, Any]:
    xs: list[float | None] = []
    ys: list[float | None] = []
    zs: list[float | None] = []
    for ln in shape.lines:
        if ln.group in groups:
            p = np.round(ln.points, 2)
            xs += [*p[:, 0].tolist(), None]
            ys += [*p[:, 1].tolist(), None]
            zs += [*p[:, 2].tolist(), None]
    return {"type": "scatter3d", "x": xs, "y": ys, "z": zs, "mode": "lines", "name": name,
            "line": style, "hoverinfo": "skip"}


def suspension_figure(deformed: SuspensionShape, reference: SuspensionShape | None,
                      title: str) -> Figure:
    """3-D view: every part in its solved pose, the design position in light grey."""
    data = []
    if reference is not None:
        data.append(_lines_trace(reference, tuple(GROUP_STYLE), "design position",
                                 {"color": "#c8c8c8", "width": 2}))
    for group, style in GROUP_STYLE.items():
        data.append(_lines_trace(deformed, (group,), GROUP_LABEL.get(group, group), style))
    symbols = {"bushing": "diamond", "spring mount": "square", "wheel centre": "circle"}
    for name, pts in deformed.markers.items():
        p = np.round(pts, 2)
        data.append({"type": "scatter3d", "x": p[:, 0].tolist(), "y": p[:, 1].tolist(),
                     "z": p[:, 2].tolist(), "mode": "markers",
                     "name": MARKER_LABEL.get(name, name),
                     "marker": {"size": 4, "symbol": symbols.get(name, "circle")},
                     "hovertemplate": name + " (%{x:.0f}, %{y:.0f}, %{z:.0f}) mm<extra></extra>"})
    layout = {**BASE_LAYOUT, "title": {"text": title, "x": 0.02},
              "margin": {"l": 10, "r": 10, "t": 40, "b": 10},
              # few ticks at the page's font size; the camera back far enough that the axis
              # titles stay inside the plot (at 1.25 / 1.05 / 0.75 they were clipped)
              "scene": {"aspectmode": "data",
                        "domain": {"x": [0.0, 1.0], "y": [0.0, 0.9]},
                        **{f"{a}axis": {"title": {"text": f"{a} [mm]",
                                                  "font": {"size": 12}},
                                        "nticks": 4, "tickfont": {"size": 11}} for a in "xyz"},
                        "camera": {"eye": {"x": -1.6, "y": 1.35, "z": 0.95}}},
              # above the scene, in a row, so it never hides a part
              "legend": {"font": {"size": 10}, "orientation": "h", "x": 0.0, "y": 1.0,
                         "yanchor": "top"},
              "uirevision": "suspension"}
    return {"data": data, "layout": layout}


# 2 x 2 subplot grid: axis suffix -> (x domain, y domain)
CELLS = {"": ([0.0, 0.44], [0.6, 1.0]), "2": ([0.56, 1.0], [0.6, 1.0]),
         "3": ([0.0, 0.44], [0.0, 0.38]), "4": ([0.56, 1.0], [0.0, 0.38])}


def _grid_layout(titles: Sequence[str], xtitles: Sequence[str], ytitles: Sequence[str],
                 uirevision: str) -> dict[str, Any]:
    layout: dict[str, Any] = {**BASE_LAYOUT, "margin": {"l": 60, "r": 10, "t": 40, "b": 50},
                              "legend": {"orientation": "h", "y": 1.12, "x": 0.0},
                              "uirevision": uirevision, "annotations": [], "shapes": []}
    for (k, (dx, dy)), t, xt, yt in zip(CELLS.items(), titles, xtitles, ytitles, strict=True):
        layout[f"xaxis{k}"] = _axis(xt, domain=dx, anchor=f"y{k}")
        layout[f"yaxis{k}"] = _axis(yt, domain=dy, anchor=f"x{k}")
        layout["annotations"].append({"text": t, "x": sum(dx) / 2, "y": dy[1], "xref": "paper",
                                      "yref": "paper", "xanchor": "center", "yanchor": "bottom",
                                      "showarrow": False, "font": {"size": 13}})
    return layout


CURVES = (
    ("toe", "toe [deg]", 180.0 / math.pi),
    ("camber", "camber [deg]", 180.0 / math.pi),
    ("spindle_x", "spindle x [mm]", 1e3),
)
KC_TITLES = ("toe, left wheel", "camber, left wheel", "spindle x, left wheel", "roll moment")
# the top row shares the bottom-left's stroke axis title (no room between the rows)
KC_X = ("", "", "left wheel stroke [mm]", "roll angle [deg]")


def _curve(x: Any, y: Any, name: str, axis: str, colour: str, dash: str, legend: bool,
           hover: str) -> dict[str, Any]:
    return {"type": "scatter", "x": np.round(np.asarray(x, float), 6).tolist(),
            "y": np.round(np.asarray(y, float), 8).tolist(), "mode": "lines", "name": name,
            "legendgroup": name, "showlegend": legend, "xaxis": f"x{axis}",
            "yaxis": f"y{axis}", "line": {"color": colour, "dash": dash, "width": 2},
            "hovertemplate": hover + "<extra></extra>"}


def kc_figure(curves: Sequence[tuple[str, StrokeResult, str, str]],
              stroke_mark: float | None = None) -> Figure:
    """Opposite-stroke K&C of the left wheel: toe, camber, spindle x vs stroke and the roll
    moment vs roll angle; `curves`: (name, result, colour, dash) each."""
    layout = _grid_layout(KC_TITLES, KC_X, [c[1] for c in CURVES] + ["M [N m]"], "kc")
    data = []
    for name, res, colour, dash in curves:
        s = res.stroke * 1e3
        w = res.wheels["left"]
        for (attr, _label, scale), axis in zip(CURVES, ("", "2", "3"), strict=True):
            data.append(_curve(s, getattr(w, attr) * scale, name, axis, colour, dash,
                               attr == "toe", f"{name}: %{{y:.4g}} at %{{x:.0f}} mm"))
        data.append(_curve(np.degrees(res.roll_angle()), res.roll_moment(), name, "4", colour,
                           dash, False, f"{name}: %{{y:.0f}} N m at %{{x:.2f}} deg"))
    # explicit ranges (an animated update does not autorange, `LIVE_ANIMATION`)
    for axis in ("", "2", "3", "4"):
        mine = [t for t in data if t["xaxis"] == f"x{axis}"]
        layout[f"xaxis{axis}"].update(range=data_range(*(t["x"] for t in mine), pad=0.02),
                                      autorange=False)
        layout[f"yaxis{axis}"].update(range=data_range(*(t["y"] for t in mine)),
                                      autorange=False)
    if stroke_mark is not None:
        for axis in ("", "2", "3"):
            layout["shapes"].append({"type": "line", "xref": f"x{axis}",
                                     "yref": f"y{axis} domain", "x0": stroke_mark * 1e3,
                                     "x1": stroke_mark * 1e3, "y0": 0, "y1": 1,
                                     "line": {"color": "#bbbbbb", "width": 1}})
    return {"data": data, "layout": layout}


def _custom(e: dict, index: int) -> list[float] | None:
    """customdata of a point: the four section variables [mm] and its population index
    (-1: not in the final population), or None when its section is unknown."""
    mm = e.get("design_mm")
    return [*(float(mm[n]) for n in VARIABLES), float(index)] if mm else None


def pareto_figure(population: Sequence[dict], front: Sequence[int], picks: dict[str, int],
                  baseline: dict | None, title: str,
                  constraint_labels: Sequence[str] = (), final: bool = True) -> Figure:
    """f1 (mass) vs f2 (deviation) of the population; the non-dominated set joined; A/B/C
    and the baseline labelled; designs that violate a constraint drawn apart (grey x), each
    point's hover with its constraint margins. customdata: `_custom` (the click loads it);
    `final`: the points are the job's final population (their index is kept)."""
    data = []
    valid = [i for i, e in enumerate(population) if e.get("feasible", True)
             and e.get("f1") is not None and e.get("f2") is not None]
    ok = [i for i in valid if population[i].get("satisfied", True)]
    bad = [i for i in valid if not population[i].get("satisfied", True)]
    fr = set(front)
    hover = "mass %{x:.3f} kg, f2 %{y:.4f}%{text}<extra>click to load</extra>"

    def margins(e: dict) -> str:
        m = e.get("margins") or []
        return "".join(f"<br>margin {lab}: {v:+.4g}" for lab, v in
                       zip(constraint_labels, m, strict=False) if v is not None)

    def pts(idx: Sequence[int]) -> dict[str, Any]:
        return {"x": [population[i]["f1"] for i in idx], "y": [population[i]["f2"] for i in idx],
                "text": [margins(population[i]) for i in idx],
                "customdata": [_custom(population[i], i if final else -1) for i in idx]}

    other = [i for i in ok if i not in fr]
    if other:
        data.append({"type": "scatter", "mode": "markers", "name": "population",
                     "marker": {"color": "#aec7e8", "size": 8}, "hovertemplate": hover,
                     **pts(other)})
    if bad:
        data.append({"type": "scatter", "mode": "markers", "name": "violates a constraint",
                     "marker": {"color": "#b0b0b0", "size": 8, "symbol": "x-thin-open",
                                "line": {"width": 2, "color": "#8a8a8a"}},
                     "hovertemplate": "violates a constraint: " + hover, **pts(bad)})
    if front:
        data.append({"type": "scatter", "mode": "lines+markers",
                     "name": "non-dominated" + (" (constraints met)" if constraint_labels
                                                else ""),
                     "marker": {"color": DESIGN_COLOUR, "size": 10}, "line": {"width": 1},
                     "hovertemplate": hover,
                     # joined in order of mass, so the line never crosses itself
                     **pts(sorted(front, key=lambda i: (population[i]["f1"],
                                                         population[i]["f2"])))})
    if picks:
        # picks that are the same design share one star and one label ('A = B')
        by_index: dict[int, list[str]] = {}
        for k, i in picks.items():
            by_index.setdefault(i, []).append(k)
        labels = [" = ".join(v) for v in by_index.values()]
        p = pts(list(by_index))
        # neighbouring picks' labels on different sides, so that they do not overprint
        sides = ("top left", "top right", "bottom right")
        data.append({"type": "scatter", "mode": "markers+text",
                     "textposition": [sides[k % 3] for k in range(len(labels))],
                     "name": "picks A/B/C",
                     "marker": {"color": FE_COLOUR, "size": 13, "symbol": "star"},
                     **p, "text": labels, "hovertext": p["text"],
                     "hovertemplate": "mass %{x:.3f} kg, f2 %{y:.4f}%{hovertext}"
                     "<extra>%{text}: click to load</extra>"})
    if baseline is not None:
        data.append({"type": "scatter", "x": [baseline["f1"]], "y": [baseline["f2"]],
                     "mode": "markers+text", "text": ["baseline"],
                     "textposition": "bottom right", "name": "baseline",
                     "customdata": [_custom(baseline, -1)],
                     "hovertext": [margins(baseline)],
                     "hovertemplate": "baseline: mass %{x:.3f} kg, f2 %{y:.4f}%{hovertext}"
                     "<extra></extra>",
                     "marker": {"color": "black", "size": 11, "symbol": "x"}})
    layout = {**BASE_LAYOUT, "title": {"text": title, "x": 0.02, "font": {"size": 12}},
              "margin": {**MARGIN, "t": 60 if "<br>" in title else 40},
              "xaxis": _axis("f1 = beam mass [kg]"),
              "yaxis": _axis("f2 = weighted K&C deviation [-]"),
              "clickmode": "event", "uirevision": "pareto",
              "legend": {"orientation": "h", "y": -0.2}}
    return {"data": data, "layout": layout}


def empty_figure(text: str) -> Figure:
    """A blank plot with `text` in the middle, wrapped (a long reason stays inside the plot)."""
    text = "<br>".join(textwrap.wrap(text, 90)) or text
    return {"data": [], "layout": {
        **BASE_LAYOUT, "margin": MARGIN, "xaxis": {"visible": False},
        "yaxis": {"visible": False},
        "annotations": [{"text": text, "showarrow": False, "x": 0.5, "y": 0.5, "xref": "paper",
                         "yref": "paper", "font": {"size": 13, "color": "#777"}}]}}


VERIFY_CURVES = (("toe_deg", "toe [deg]"), ("camber_deg", "camber [deg]"),
                 ("spindle_x_mm", "spindle x [mm]"))


def verify_figure(fe: dict, model: dict, model_name: str) -> Figure:
    """FE-identified beam vs the beam model: opposite-stroke curves (left wheel) and roll
    moment; `fe`, `model`: curve dicts of the verification job (mm, deg, N m)."""
    layout = _grid_layout(KC_TITLES, KC_X, [c[1] for c in VERIFY_CURVES] + ["M [N m]"],
                          "verify")
    data = []
    for name, cur, colour, dash in (("FE-identified", fe, FE_COLOUR, "solid"),
                                    (model_name, model, DESIGN_COLOUR, "dash")):
        for (key, _label), axis in zip(VERIFY_CURVES, ("", "2", "3"), strict=True):
            data.append(_curve(cur["stroke_mm"], cur[key], name, axis, colour, dash,
                               key == "toe_deg", f"{name}: %{{y:.4g}} at %{{x:.0f}} mm"))
        data.append(_curve(cur["roll_angle_deg"], cur["roll_moment_Nm"], name, "4", colour,
                           dash, False, f"{name}: %{{y:.0f}} N m at %{{x:.2f}} deg"))
    return {"data": data, "layout": layout}


STRESS_CASES = ("roll", "lateral", "cornering")


def verify_stress_figure(fe: dict, model: dict, model_name: str) -> Figure | None:
    """Beam stress of the strength load cases (`twistbeam.suspension.stress`): peak surface
    von Mises and amplitude [MPa] per case, FE-identified stress model vs the beam model's
    (bars side by side); None when the FE-identified beam has no stress."""
    cases = [c for c in STRESS_CASES if f"stress_{c}_peak_MPa" in fe]
    if not cases:
        return None
    cats = [f"{c} {what}" for c in cases for what in ("peak", "amplitude")]
    keys = [f"stress_{c}_{what}_MPa" for c in cases for what in ("peak", "amplitude")]
    data = []
    for name, src, colour in (("FE-identified", fe, FE_COLOUR),
                              (model_name, model, DESIGN_COLOUR)):
        ys = [src.get(k) for k in keys]
        if all(y is None for y in ys):
            name += " (no stress model)"
        data.append({"type": "bar", "name": name, "x": cats,
                     "y": [None if y is None else round(float(y), 3) for y in ys],
                     "marker": {"color": colour},
                     "hovertemplate": name + ": %{y:.1f} MPa<extra>%{x}</extra>"})
    layout = {**BASE_LAYOUT, "barmode": "group", "margin": MARGIN,
              "title": {"text": "beam stress of the strength load cases: peak surface von "
                        "Mises and amplitude (reversed load)", "x": 0.02},
              "xaxis": _axis(""), "yaxis": _axis("stress [MPa]", rangemode="tozero"),
              "legend": {"orientation": "h", "y": -0.15}, "uirevision": "verify-stress"}
    return {"data": data, "layout": layout}

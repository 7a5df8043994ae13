"""Figures of the Families tab as plain Plotly dicts (as `twistbeam.webapp.figures`): the
section drawing of any family at true scale (the wall with its real thickness, the midline,
the centroid, the shear centre, the overall dimensions) and a 3-D view of the whole beam (its
midline surface along y, the wall outline at the ends and, for the tube, in the middle).

Everything drawn comes from the family's own definition (`twistbeam.sections`): the wall is
`MidPath.wall_outlines`, the outline sectionproperties analyses (the open V: its `Section`'s
own); the beam's rows are `FamilySection.mesh_rows`, the shell mesh's rows (the tube's
flattened middle, transitions and round ends). Lengths on screen in mm: x forward, y along
the beam (left +), z up (docs/conventions.md section 3)."""

from __future__ import annotations

from typing import Any

import numpy as np

from twistbeam.sections import FamilySection
from twistbeam.sections.geometry import MidPath, dedupe
from twistbeam.sections.open_v import OpenV
from twistbeam.sections.tube import Tube, TubeParams
from twistbeam.webapp.figures import BASE_LAYOUT, DESIGN_COLOUR, FE_COLOUR, MARGIN, Figure, _axis

ROUND_COLOUR = "#ff7f0e"
#: segments round the section in the 3-D view (the shell mesh's count is coarser)
N_ACROSS_3D = 72
#: the 3-D view draws the beam axis at this fraction of its length (a 1.2 m beam of a
#: 100 mm section drawn at true scale is a thin stick); said in the figure's title
Y_SCALE = 1.0 / 4.0


def wall_polygon(path: MidPath, T: float) -> np.ndarray:
    """The wall of thickness T [m] about `path` as one outline [mm], (N, 2): an open wall's
    outline; a closed wall's outer face, then its inner face the other way round, joined
    by a cut across the wall (a keyhole: its fill leaves the hole empty, its shoelace area is
    the wall's area)."""
    shell, holes = path.wall_outlines(T)
    s = dedupe(shell) * 1e3
    if not holes:
        return np.vstack([s, s[:1]])
    h = dedupe(holes[0])[::-1] * 1e3  # clockwise
    k = int(np.argmin(np.linalg.norm(h - s[0], axis=1)))  # the cut: shortest way across
    h = np.roll(h, -k, axis=0)
    return np.vstack([s, s[:1], h, h[:1], s[:1]])


def section_outline(section: FamilySection) -> np.ndarray:
    """The mid-section's wall outline [mm] that its properties were computed on: the open
    V's own (`Section.wall_polygon`, whose properties every V result uses), every other
    family's `wall_polygon` of its path."""
    if isinstance(section, OpenV):
        p = section.v_section.wall_polygon() * 1e3
        return np.vstack([p, p[:1]])
    return wall_polygon(section.path, section.thickness)


def _xy(poly: np.ndarray) -> tuple[list[float], list[float]]:
    p = np.round(poly, 4)  # 0.1 micrometre: below any drawn or tested size
    return p[:, 0].tolist(), p[:, 1].tolist()


def _wall_trace(path: MidPath, T: float, name: str, colour: str, fill: str) -> dict[str, Any]:
    x, y = _xy(wall_polygon(path, T))
    return {"type": "scatter", "x": x, "y": y, "fill": "toself", "mode": "lines",
            "name": name, "hoverinfo": "skip", "line": {"color": colour, "width": 1.2},
            "fillcolor": fill}


def _midline(path: MidPath) -> np.ndarray:
    m = path.sample(path.fine_counts(48)).points * 1e3
    return np.vstack([m, m[:1]]) if path.closed else m


def _dimensions(poly: np.ndarray) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """Overall width (x) and height (z) of the wall as dimension lines below and left of
    it: (traces, annotations)."""
    lo, hi = poly.min(axis=0), poly.max(axis=0)
    size = float(max(hi - lo))
    off = 0.12 * size
    yb, xl = lo[1] - off, lo[0] - off
    line = {"color": "#555555", "width": 1}
    traces = [{"type": "scatter", "mode": "lines+markers", "showlegend": False,
               "hoverinfo": "skip", "line": line,
               "marker": {"symbol": "line-ns-open" if k == 0 else "line-ew-open",
                          "size": 10, "color": "#555555"},
               "x": xs, "y": ys}
              for k, (xs, ys) in enumerate((([lo[0], hi[0]], [yb, yb]),
                                            ([xl, xl], [lo[1], hi[1]])))]
    ann = [{"x": 0.5 * (lo[0] + hi[0]), "y": yb, "text": f"{hi[0] - lo[0]:.1f} mm",
            "showarrow": False, "yshift": -10, "font": {"size": 11}},
           {"x": xl, "y": 0.5 * (lo[1] + hi[1]), "text": f"{hi[1] - lo[1]:.1f} mm",
            "showarrow": False, "xshift": -8, "textangle": -90, "font": {"size": 11}}]
    return traces, ann


def _tube_extra(section: Tube) -> list[dict[str, Any]]:
    """The round end's wall and the midline half way through a transition."""
    tp = section.params
    assert isinstance(tp, TubeParams)
    out = [_wall_trace(section.round_path(), section.thickness, "round end (wall)",
                       ROUND_COLOUR, "rgba(255,127,14,0.25)")]
    if tp.transition_mm > 0:
        y = 0.5e-3 * (tp.mid_length_mm + tp.transition_mm)
        ring = section.mesh_rows(np.array([y]), N_ACROSS_3D)[0] * 1e3
        ring = np.vstack([ring, ring[:1]])
        x, z = _xy(ring)
        out.append({"type": "scatter", "x": x, "y": z, "mode": "lines", "hoverinfo": "skip",
                    "name": "transition, half way (midline)",
                    "line": {"color": "#2ca02c", "dash": "dot", "width": 1.2}})
    return out


def family_section_figure(section: FamilySection) -> Figure:
    """The mid-section at true scale [mm]: the wall (filled; a closed wall with its hole),
    its midline dashed, the centroid and shear centre of sectionproperties, the overall
    dimensions; the tube also with its round end and a transition's midline."""
    p = section.properties
    data: list[dict[str, Any]] = []
    if isinstance(section, Tube):
        data += _tube_extra(section)
    x, y = _xy(section_outline(section))
    data.append({"type": "scatter", "x": x, "y": y, "fill": "toself", "mode": "lines",
                 "name": "wall (mid-section)", "hoverinfo": "skip",
                 "line": {"color": DESIGN_COLOUR, "width": 1.2},
                 "fillcolor": "rgba(31,119,180,0.45)"})
    x, y = _xy(_midline(section.path))
    data.append({"type": "scatter", "x": x, "y": y, "mode": "lines", "name": "midline",
                 "hoverinfo": "skip", "line": {"color": "black", "dash": "dash", "width": 0.8}})
    dims, ann = _dimensions(section_outline(section))
    data += dims
    data.append({"type": "scatter", "x": [p.centroid[0] * 1e3], "y": [p.centroid[1] * 1e3],
                 "mode": "markers", "name": "centroid",
                 "marker": {"symbol": "circle-cross-open", "size": 12, "color": "black"},
                 "hovertemplate": "centroid x %{x:.2f} mm, z %{y:.2f} mm<extra></extra>"})
    data.append({"type": "scatter", "x": [p.shear_centre[0] * 1e3],
                 "y": [p.shear_centre[1] * 1e3], "mode": "markers", "name": "shear centre",
                 "marker": {"symbol": "x", "size": 11, "color": FE_COLOUR},
                 "hovertemplate": "shear centre x %{x:.2f} mm, z %{y:.2f} mm<extra></extra>"})
    title = f"{section.family} section, true scale, T = {section.params.T_mm:g} mm"
    layout = {**BASE_LAYOUT, "title": {"text": title, "x": 0.02, "y": 0.98, "yanchor": "top"},
              "margin": {**MARGIN, "t": 95}, "xaxis": _axis("x forward [mm]"),
              "yaxis": _axis("z up [mm]", scaleanchor="x", scaleratio=1), "annotations": ann,
              "legend": {"orientation": "h", "x": 0.0, "xanchor": "left", "y": 1.02,
                         "yanchor": "bottom", "font": {"size": 10}},
              "uirevision": section.family}
    return {"data": data, "layout": layout}


def beam_rows(section: FamilySection) -> tuple[np.ndarray, np.ndarray]:
    """(row y [m], (rows, nodes, 2) midline points [m]) of the 3-D view: the shell mesh's
    rows (`mesh_rows`) at the ends, and for the tube every 10 mm through its transitions;
    a closed section's rows repeat their first node at the end (a closed surface)."""
    L = section.template.length
    y = np.linspace(-0.5 * L, 0.5 * L, 3)
    if isinstance(section, Tube):
        tp = section.params
        assert isinstance(tp, TubeParams)
        a = 0.5e-3 * tp.mid_length_mm
        b = a + 1e-3 * tp.transition_mm
        ramp = np.linspace(a, b, max(2, int(np.ceil((b - a) / 0.01)) + 1))
        y = np.unique(np.concatenate([y, ramp, -ramp, [a + 1e-9, -a - 1e-9]]))
        y = y[np.abs(y) <= 0.5 * L]
    rows = section.mesh_rows(y, N_ACROSS_3D)
    if section.closed:
        rows = np.concatenate([rows, rows[:, :1]], axis=1)
    return y, rows


def _outline_3d(path: MidPath, T: float, y_mm: float, name: str, colour: str,
                legend: bool) -> dict[str, Any]:
    poly = wall_polygon(path, T)
    return {"type": "scatter3d", "mode": "lines", "name": name, "showlegend": legend,
            "legendgroup": name, "hoverinfo": "skip", "line": {"color": colour, "width": 3},
            "x": np.round(poly[:, 0], 3).tolist(),
            "y": [round(y_mm, 3)] * len(poly),
            "z": np.round(poly[:, 1], 3).tolist()}


def _aspect(X: np.ndarray, Y: np.ndarray, Z: np.ndarray) -> dict[str, float]:
    """The scene's box: true proportions, but y (the beam axis) at `Y_SCALE`."""
    ext = np.array([np.ptp(X), np.ptp(Y) * Y_SCALE, np.ptp(Z)])
    ext = ext / ext.max()
    return {"x": float(ext[0]), "y": float(ext[1]), "z": float(ext[2])}


def family_beam_figure(section: FamilySection) -> Figure:
    """3-D view of the beam [mm]: the midline surface from end to end (the shell mesh's
    surface), coloured flattened -> round for the tube, and the true-thickness wall outline
    at both ends (the tube: also in the middle)."""
    y, rows = beam_rows(section)
    L_mm = section.template.length * 1e3
    X, Z = rows[..., 0] * 1e3, rows[..., 1] * 1e3
    Y = np.repeat((y * 1e3)[:, None], rows.shape[1], axis=1)
    tube = isinstance(section, Tube)
    f = section.blend(y) if isinstance(section, Tube) else np.zeros_like(y)
    colour = np.repeat(f[:, None], rows.shape[1], axis=1)
    data: list[dict[str, Any]] = [{
        "type": "surface", "name": "midline surface", "showlegend": True,
        "x": np.round(X, 3).tolist(), "y": np.round(Y, 3).tolist(),
        "z": np.round(Z, 3).tolist(), "surfacecolor": np.round(colour, 3).tolist(),
        "cmin": 0.0, "cmax": 1.0, "showscale": False, "opacity": 0.9,
        "colorscale": [[0.0, DESIGN_COLOUR], [1.0, ROUND_COLOUR if tube else DESIGN_COLOUR]],
        "hoverinfo": "skip"}]
    T = section.thickness
    end_path = section.round_path() if isinstance(section, Tube) else section.path
    end_name = "round end wall" if tube else "end wall"
    for k, yy in enumerate((-0.5 * L_mm, 0.5 * L_mm)):
        data.append(_outline_3d(end_path, T, yy, end_name, "black", k == 0))
    if tube:
        data.append(_outline_3d(section.path, T, 0.0, "flattened wall (mid-beam)",
                                FE_COLOUR, True))
    note = "; blue flat, orange round" if tube else ""
    layout = {**BASE_LAYOUT,
              "title": {"text": f"{section.family} beam, {L_mm:.0f} mm (y at 1/"
                                f"{1 / Y_SCALE:.0f} scale{note})", "x": 0.02, "y": 0.98,
                        "yanchor": "top"},
              "margin": {"l": 0, "r": 0, "t": 60, "b": 0},
              "legend": {"orientation": "h", "x": 0.0, "y": 1.0, "yanchor": "bottom",
                         "font": {"size": 10}},
              "scene": {"aspectmode": "manual", "aspectratio": _aspect(X, Y, Z),
                        "xaxis": {"title": {"text": "x [mm]"}, "nticks": 4},
                        "yaxis": {"title": {"text": "y [mm]"}},
                        "zaxis": {"title": {"text": "z [mm]"}, "nticks": 4},
                        "camera": {"eye": {"x": 1.05, "y": -1.0, "z": 0.55}}},
              "uirevision": section.family}
    return {"data": data, "layout": layout}

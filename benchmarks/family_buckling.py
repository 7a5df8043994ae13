"""A family's (the U's, the hat's, the downward V's) lumped buckling factor
(`twistbeam.suspension.buckling_family`: finite strips of its
wall under its bending and warping stresses, no fitted constant) against CalculiX
eigen-buckling of the same beam under the same strength cases (`twistbeam.reference.
buckling_check`: the lumped model's hinge moments fitted by end loads, the shell beam tied by
rigid end rings, one end clamped, linear *BUCKLE of the load and of its reverse), and the
lumped stress across the wall against CalculiX's own static prestress at the hinges nearest
the ends. Writes docs/results/families/<prefix>_buckling_<tag>.json (prefix 'u' for the U
family, its plain U and its hat; else the family's name).

    PYTHONPATH=. python benchmarks/family_buckling.py [--family u_hat|hat|down_v]
        [--params '{"web_mm": 100, ...}'] [--tag example] [--across 24] [--links 24]
        [--cases roll,lateral,cornering] [--beam <campaign>/samples/<name>/beam.json]

Beam: the shipped surrogate's prediction of the design (the section's own: for the U family
the plain U's, or the hat's for a hat; at a training design, its own FE-identified beam),
or with --beam an identified beam (a campaign sample's beam.json; its own parameters).
About 30 s of CalculiX per case and sign on a quiet core (24 links, 24 elements across).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from twistbeam.io import atomic_write_json
from twistbeam.lumped.beam import LumpedBeam
from twistbeam.mesh import BeamMesh, MeshSettings
from twistbeam.reference.buckling_check import EndLoads, beam_buckle, case_end_loads
from twistbeam.sections import make_section
from twistbeam.surrogate.family_campaign import section_family
from twistbeam.surrogate.family_model import load_shipped_family
from twistbeam.suspension import buckling_family as bf
from twistbeam.suspension.evaluation import _baseline, _cached_model
from twistbeam.suspension.kc import KCSettings
from twistbeam.suspension.load_cases import CASE_NAMES, StressLoadCases
from twistbeam.suspension.stress import stress_responses

EXAMPLES = {"u_hat": {"web_mm": 100.0, "height_mm": 70.0, "flange_mm": 0.0, "T_mm": 4.0,
                      "R_mm": 10.0},
            # the hat's surrogate holds R at 10 mm
            "hat": {"web_mm": 100.0, "height_mm": 70.0, "flange_mm": 28.5, "T_mm": 4.0,
                    "R_mm": 10.0},
            "down_v": {"leg_mm": 85.0, "T_mm": 5.5, "R_mm": 20.0, "included_angle_deg": 90.0}}


def lumped(sec, beam) -> tuple[dict, dict, np.ndarray]:
    """The lumped factors, the solved hinge states per case and the hinges' y."""
    model = _cached_model(beam, _baseline(), KCSettings())
    solved: dict = {}
    stress_responses(model, StressLoadCases(), solved)
    states = {k: cs.hinges for k, cs in solved.items()}
    t = time.process_time()
    r = bf.family_buckling_responses(model, sec, StressLoadCases(), states)
    r["cpu_s"] = time.process_time() - t
    return r, states, np.array([h.point[1] for h in beam.hinges])


def prestress_check(res, ws: bf.WallStrips, state, y: np.ndarray, y_end: float, hinge: int
                    ) -> dict:
    """CalculiX's membrane axial stress on the ring at the hinge's y against the lumped
    compression there (bending + warping), both at the strip nodes (nearest FE node)."""
    g = res.grid
    on = np.flatnonzero(np.abs(g.nodes[:, 1] - y[hinge]) < 1e-9)
    fe_xz = g.nodes[on][:, [0, 2]]
    near = on[np.argmin(np.linalg.norm(fe_xz[None] - ws.nodes[:, None], axis=-1), axis=1)]
    fe = -res.membrane_stress[near, 1]  # compression positive
    phi2 = bf.twist_curvature(state.twist, y, ws.decay, y_end)
    lum = bf.compression(ws, state.Mx, state.Mz, phi2)[hinge]
    bend = bf.compression(ws, state.Mx, state.Mz, 0.0 * phi2)[hinge]
    scale = float(np.abs(fe).max())
    return {"hinge": hinge, "y_m": float(y[hinge]), "fe_MPa": (fe * 1e-6).round(2).tolist(),
            "lumped_MPa": (lum * 1e-6).round(2).tolist(),
            "lumped_bending_only_MPa": (bend * 1e-6).round(2).tolist(),
            "max_abs_diff_over_fe_peak": float(np.abs(lum - fe).max() / scale),
            "peak_compression_fe_MPa": float(fe.max() * 1e-6),
            "peak_compression_lumped_MPa": float(lum.max() * 1e-6)}


def fe_case(mesh, loads: EndLoads, sgn: int) -> tuple[float, dict, object]:
    """CalculiX factor of one sign, where its mode peaks, and the result."""
    el = EndLoads(force=[sgn * v for v in loads.force], moment=[sgn * v for v in loads.moment],
                  point=loads.point, y_end=loads.y_end, fit_residual=loads.fit_residual)
    r = beam_buckle(mesh, el)
    pos = r.factors[r.factors > 0]
    m = int(np.argmin(np.where(r.factors > 0, r.factors, np.inf)))
    i = int(np.argmax(np.linalg.norm(r.modes[m], axis=1)))
    return (float(pos.min()) if len(pos) else float("inf"),
            {"x_mm": r.grid.nodes[i, 0] * 1e3, "y_mm": r.grid.nodes[i, 1] * 1e3,
             "z_mm": r.grid.nodes[i, 2] * 1e3, "wall_s": r.wall_time}, r)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--family", default="u_hat", choices=sorted(EXAMPLES))
    ap.add_argument("--params", default=None)
    ap.add_argument("--beam", default=None, help="an identified beam (.json: a campaign "
                    "sample's beam.json) instead of the surrogate's prediction; its own "
                    "parameters")
    ap.add_argument("--tag", default="example")
    ap.add_argument("--across", type=int, default=24)
    ap.add_argument("--links", type=int, default=24)
    ap.add_argument("--cases", default=",".join(CASE_NAMES))
    ap.add_argument("--reuse-fe", action="store_true", help="keep the CalculiX factors of "
                    "the existing JSON of this tag and recompute the lumped side only (after a "
                    "change of the lumped model; the FE does not depend on it)")
    a = ap.parse_args()
    family = section_family(a.family)  # the hat is a U-family section
    if a.beam:
        beam = LumpedBeam.load(a.beam)
        key = beam.provenance.family
        assert key is not None and key["family"] == family
        sec = bf.family_section(key)
        source = f"identified beam {a.beam}"
    else:
        sec = make_section(family, json.loads(a.params) if a.params else EXAMPLES[a.family])
        sur = load_shipped_family(sec.surrogate_name())  # the hat: its own surrogate
        assert sur is not None
        beam = sur.predict(sec)
        source = sur.id
    lum, states, y = lumped(sec, beam)
    print("lumped", lum, flush=True)
    ws = bf.wall_strips(sec)
    k = a.across // 3
    ms = MeshSettings(n_links=a.links, across_lower=k, across_arc=k, across_upper=a.across - 2 * k)
    mesh = BeamMesh(sec, ms)
    loads = case_end_loads(None, beam, StressLoadCases())  # type: ignore[arg-type]
    out: dict = {"family": a.family, "params": sec.params.model_dump(),
                 "mesh": {"n_links": a.links, "across": a.across},
                 "lumped": lum, "cases": {}, "surrogate": source}
    prefix = "u" if family == "u_hat" else family
    path = Path(f"docs/results/families/{prefix}_buckling_{a.tag}.json")
    old = json.loads(path.read_text())["cases"] if a.reuse_fe else {}
    for c in a.cases.split(","):
        if c in old:
            row = {**old[c], "lumped": lum[f"buckling_{c}_factor"], "fe_reused": True}
            row["error"] = row["lumped"] / row["fe"] - 1.0
            out["cases"][c] = row
            print(c, "FE", row["fe"], "lumped", row["lumped"], f"{100 * row['error']:+.1f} %")
            continue
        row: dict = {"fit_residual": loads[c].fit_residual}
        for sgn in (1, -1):
            f, where, res = fe_case(mesh, loads[c], sgn)
            row[f"fe_{'plus' if sgn > 0 else 'minus'}"] = f
            row[f"mode_{'plus' if sgn > 0 else 'minus'}"] = where
            if sgn > 0:
                row["prestress"] = [prestress_check(res, ws, states[c][0], y, loads[c].y_end, h)
                                    for h in (0, 1, len(y) - 1)]
            print(c, sgn, f, where, flush=True)
        row["fe"] = min(row["fe_plus"], row["fe_minus"])
        row["lumped"] = lum[f"buckling_{c}_factor"]
        row["error"] = row["lumped"] / row["fe"] - 1.0
        out["cases"][c] = row
        print(c, "FE", row["fe"], "lumped", row["lumped"], f"{100 * row['error']:+.1f} %",
              flush=True)
    fe_all = min(r["fe"] for r in out["cases"].values())
    out["buckling_factor"] = {"fe": fe_all, "lumped": lum["buckling_factor"],
                              "error": lum["buckling_factor"] / fe_all - 1.0}
    atomic_write_json(path, out)
    print("wrote", path, out["buckling_factor"])


if __name__ == "__main__":
    main()

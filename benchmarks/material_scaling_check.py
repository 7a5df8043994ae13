"""The material scaling against the project's own shell FE run in the other material.

    PYTHONPATH=. python benchmarks/material_fe.py --out results/material_fe
    PYTHONPATH=. python benchmarks/material_scaling_check.py --fe results/material_fe \
        [--out docs/results/materials/fe_check]

For each material other than S355 in the FE directory (`benchmarks/material_fe.py`): the
beam identified from that material's own FE against the S355 beam identified from the S355
FE of the same design, scaled to the material (`twistbeam.surrogate.material_scale`). Compared:
the hinge springs (kx, kz, the twist moment at 1/4 .. 1 of each hinge's identified range,
the shear and axial springs, the Wagner coupling), the twist stress table, and the K&C,
strength, fatigue, buckling and abuse responses of the `lightweight` case's settings on the
baseline car. Writes check.json and check.md. Seconds.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from twistbeam.io import atomic_write_text
from twistbeam.lumped.beam import LumpedBeam
from twistbeam.materials import material
from twistbeam.optimise.cases import load_case
from twistbeam.section import STEEL
from twistbeam.surrogate.hot_spot import WeldToeHotSpots
from twistbeam.surrogate.material_scale import scale_beam
from twistbeam.suspension.evaluation import evaluate_responses

RESPONSES = ("roll_stiffness_Nm_per_deg", "bump_toe_deg", "rebound_toe_deg", "bump_camber_deg",
             "lateral_steer_deg_per_kN", "lateral_camber_deg_per_kN", "stress_peak_MPa",
             "abuse_stress_peak_MPa", "weld_hotspot_MPa", "fatigue_damage", "buckling_factor")


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    """Largest |a - b| / max|b| [-] (relative to the quantity's own scale)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def spring_errors(scaled: LumpedBeam, fe: LumpedBeam) -> dict[str, float]:
    """Largest relative difference per identified quantity, scaled S355 vs the FE's own."""
    out = {"kx": _rel([h.kx for h in scaled.hinges], [h.kx for h in fe.hinges]),
           "kz": _rel([h.kz for h in scaled.hinges], [h.kz for h in fe.hinges])}
    tw = 0.0
    for s, f in zip(scaled.hinges, fe.hinges, strict=True):
        th = np.array([0.25, 0.5, 0.75, 1.0]) * float(f.twist.table[0][-1])
        tw = max(tw, _rel(s.twist.moment(th), f.twist.moment(th)))
    out["twist_moment"] = tw
    if fe.hinges[0].translational is not None:
        a = np.array([h.translational for h in scaled.hinges])
        b = np.array([h.translational for h in fe.hinges])
        out["shear_springs"] = _rel(a[:, [0, 2]], b[:, [0, 2]])
        out["axial_spring"] = _rel(a[:, 1], b[:, 1])
    out["wagner_coupling"] = _rel([h.twist_bending for h in scaled.hinges],
                                  [h.twist_bending for h in fe.hinges])
    if scaled.stress is not None and fe.stress is not None:
        out["twist_stress_table"] = _rel(scaled.stress.arrays()["twist"],
                                         fe.stress.arrays()["twist"])
        out["unit_stress"] = _rel(scaled.stress.arrays()["unit"], fe.stress.arrays()["unit"])
    out["mass"] = abs(scaled.mass / fe.mass - 1.0)
    return out


def response_errors(scaled: LumpedBeam, fe: LumpedBeam) -> dict[str, dict[str, float]]:
    """The lightweight case's responses of both beams on the baseline car."""
    kc = load_case("lightweight").kc
    a = evaluate_responses(scaled, None, kc, WeldToeHotSpots()).model_dump()
    b = evaluate_responses(fe, None, kc, WeldToeHotSpots()).model_dump()
    return {k: {"scaled_S355": float(a[k]), "own_fe": float(b[k]),
                "rel": abs(float(a[k]) / float(b[k]) - 1.0)}
            for k in RESPONSES if a.get(k) is not None and b.get(k) is not None}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fe", default="results/material_fe")
    ap.add_argument("--out", default="docs/results/materials/fe_check")
    a = ap.parse_args()
    fe_dir, out = Path(a.fe), Path(a.out)
    runs = json.loads((fe_dir / "runs.json").read_text())
    ref = LumpedBeam.load(fe_dir / "S355" / "beam.json")
    res: dict = {"design_mm": runs["design_mm"], "runs": runs["runs"], "materials": {}}
    for r in runs["runs"]:
        name, tag = r["material"], r.get("dir", r["material"])
        if name == "S355":
            continue
        own = LumpedBeam.load(fe_dir / tag / "beam.json")
        if own.provenance.material is None:  # identified before identify named it
            m = material(name)
            own.provenance = own.provenance.model_copy(update={"material": {
                "name": name, "E": m.E, "nu": m.nu, "density": m.density}})
        scaled = scale_beam(ref, STEEL, material(name))
        res["materials"][tag] = {"springs": spring_errors(scaled, own),
                                 "responses": response_errors(scaled, own),
                                 "bend_force_N": r.get("bend_force_N"),
                                 "bend_moment_Nm": r.get("bend_moment_Nm")}
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out / "check.json", json.dumps(res, indent=2) + "\n")
    atomic_write_text(out / "check.md", _markdown(res))
    print(_markdown(res))


def _markdown(res: dict) -> str:
    mats = list(res["materials"])
    lines = [f"# Material scaling vs the shell FE in the material (V {res['design_mm']} mm)",
             "", "Largest relative difference, S355 FE scaled vs the material's own FE:", "",
             "| quantity | " + " | ".join(mats) + " |", "|---|" + "---|" * len(mats)]
    for k in res["materials"][mats[0]]["springs"]:
        lines.append(f"| {k} | " + " | ".join(
            f"{res['materials'][m]['springs'][k]:.2e}" for m in mats) + " |")
    lines += ["", "| response | " + " | ".join(f"{m} scaled / own FE / rel" for m in mats)
              + " |", "|---|" + "---|" * len(mats)]
    for k in res["materials"][mats[0]]["responses"]:
        cells = []
        for m in mats:
            v = res["materials"][m]["responses"][k]
            cells.append(f"{v['scaled_S355']:.5g} / {v['own_fe']:.5g} / {v['rel']:.1e}")
        lines.append(f"| {k} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()

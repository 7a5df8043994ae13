"""CalculiX eigen-buckling of the picks of a `twistbeam run` (its picks.json), on the mesh of
`buckling_study.py`, beside the lumped factor the run reported: the check behind the
README's "buckling factor: lumped / CalculiX" column. Resumable (picks already in the output
file are kept).

    PYTHONPATH=. python benchmarks/buckling_picks.py RUN_DIR [--out FILE]

Writes FILE (default docs/results/stability/margin_picks.json) and the governing mode's PNG
and VTU per pick beside it (`twistbeam.reference.buckling_check`). A run with free layout
variables (the `axle` case) has each pick's layout in picks.json: the beam loads then come
from the suspension with that layout applied to the vehicle (`apply_layout`: beam line,
section angle, bushings, coil), as the run's own buckling factor did; the shell model is in
the section's own frame, in which the hinges report their moments.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

from buckling_study import STUDY_MESH

from twistbeam.design import Design
from twistbeam.io import atomic_write_json
from twistbeam.reference.buckling_check import design_buckling
from twistbeam.surrogate.model import load_shipped
from twistbeam.suspension.layout import Layout, apply_layout
from twistbeam.suspension.template import baseline_template


def _cpu() -> float:
    """CPU time [s] of this process and its finished children (ccx)."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("run_dir", type=Path, help="a `twistbeam run` output folder (picks.json)")
    ap.add_argument("--out", type=Path, default=Path("docs/results/stability/margin_picks.json"))
    ap.add_argument("--tag", default="margin", help="prefix of the mode files' names")
    a = ap.parse_args()
    picks = json.loads((a.run_dir / "picks.json").read_text())
    a.out.parent.mkdir(parents=True, exist_ok=True)
    result: dict = (json.loads(a.out.read_text()) if a.out.exists()
                    else {"machine": platform.node(), "run": str(a.run_dir), "picks": {}})
    sur = load_shipped()
    for p in picks:
        name = p["design"]
        if name == "baseline" or name in result["picks"]:
            continue
        mm = (p["L_upper_mm"], p["L_lower_mm"], p["T_mm"], p["R_mm"])
        d = Design.from_mm(*mm)
        layout = Layout(**p.get("layout", {}))
        template = apply_layout(baseline_template(), layout)
        t0, c0 = time.perf_counter(), _cpu()
        r = design_buckling(d, sur.predict(d, extrapolate=True), mesh_settings=STUDY_MESH,
                            template=template, out=a.out.parent, tag=f"{a.tag}_{name}")
        r["wall_time_s"] = time.perf_counter() - t0
        r["cpu_time_s (this process and its ccx children)"] = _cpu() - c0
        r["layout"] = layout.given()
        r["lumped_factor"] = p["responses"].get("buckling_factor")
        result["picks"][name] = r
        print(f"{name} {tuple(round(v, 2) for v in mm)}: CalculiX {r['buckling_factor']:.3f} "
              f"({r['governing']}), lumped {r['lumped_factor']:.3f}, "
              f"{r['wall_time_s']:.0f} s", flush=True)
        atomic_write_json(a.out, result)


if __name__ == "__main__":
    main()

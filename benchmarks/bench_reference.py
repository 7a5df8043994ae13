"""Figure 13 as ratios: wall time of the lumped, flexible-body and full nonlinear FE models for
the SAME K&C sweep (opposite + parallel stroke and the lateral-force test, same and opposite
direction), measured in one run (`twistbeam.reference.study.run_study`). Baseline design.

Mesh: the coarse study mesh (12 x 8 shells around) and a 5 mm grid by default, so the
benchmark takes ~1 min; `run(coarse=False)` uses the default mesh. The lumped model is kc's
SuspensionModel with kc's test functions (the production fast path), timed with its build and,
separately, with the built model reused (`update`). Offline steps (virtual tests +
identification, Craig-Bampton reduction) are reported, not included. Goals (docs/validation.md):
lumped >= 5x faster than the flexible body, >= 500x faster than the full FE.
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def run(coarse: bool = True, step_mm: float = 5.0) -> dict:
    from twistbeam.design import DESIGN_SPACE
    from twistbeam.fe import FESettings, MeshSpec
    from twistbeam.lumped.identify import IdentifySettings
    from twistbeam.mesh import MeshSettings
    from twistbeam.reference.study import COARSE_MESH, run_study
    from twistbeam.suspension.kc import KCSettings

    mesh = COARSE_MESH if coarse else MeshSettings()
    ids = IdentifySettings(n=mesh.n_links, fe=FESettings(mesh=MeshSpec(**mesh.__dict__))
                           .model_dump()) if coarse else IdentifySettings()
    kc = KCSettings(stroke_step=step_mm * 1e-3)
    res = run_study(DESIGN_SPACE.baseline(), mesh=mesh, kc=kc, identify_settings=ids,
                    beam_fe=False, n_modes=12)
    t = res.times
    el = res.errors("lumped")
    return {
        "mesh": mesh.__dict__, "grid_points": len(kc.grid), "n_links": ids.n,
        "lumped_s": t["lumped"], "lumped_reused_s": t["lumped_reused"],
        "flexible_s": t["flexible"], "full_fe_s": t["full_fe"],
        "flexible_over_lumped": t["flexible"] / t["lumped"],
        "full_fe_over_lumped": t["full_fe"] / t["lumped"],
        "flexible_over_lumped_reused": t["flexible"] / t["lumped_reused"],
        "full_fe_over_lumped_reused": t["full_fe"] / t["lumped_reused"],
        "offline_s": res.offline,
        "lumped_rmse_pct": {r: el[r]["rmse_pct"] for r in ("toe", "camber", "spindle_x",
                                                          "roll_moment")},
        "lumped_roll_stiffness_err_pct": el["roll_stiffness"]["err_pct"],
        "lumped_lateral_steer_err_pct": el["lateral_steer_deg_per_kN"]["err_pct"],
    }


if __name__ == "__main__":
    import json

    print(json.dumps(run(), indent=1))

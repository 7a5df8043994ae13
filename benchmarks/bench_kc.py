"""K&C speed: one design evaluation of the baseline lumped model (opposite stroke on the 41-point
grid + the lateral-force test, same and opposite), build and solve timed separately, and with
model reuse (`SuspensionModel.update`). Goal (DESIGN.md 7 / issue 5): <= 20 ms per evaluation
on one core. The beam is the beam-theory baseline (tests/beam_theory.py), n = 24."""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))


def _t(fn, repeat: int) -> list[float]:
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return out


def run(repeat: int = 15) -> dict:
    from beam_theory import beam_theory_beam

    from twistbeam.design import DESIGN_SPACE
    from twistbeam.suspension import kc
    from twistbeam.suspension.model import SuspensionModel
    from twistbeam.suspension.template import baseline_template

    tpl = baseline_template()
    settings = kc.KCSettings()
    beams = {kind: [beam_theory_beam(kind=kind),
                    beam_theory_beam(DESIGN_SPACE.from_normalised([0.5, -0.5, -0.5, 0.5]),
                                     kind=kind)] for kind in ("eq1", "table")}
    SuspensionModel(tpl, beams["eq1"][0])  # warm-up (imports)
    fig: dict[str, object] = {"grid_points": len(settings.grid), "n_links": 24,
                              "repeats": repeat}
    for kind, (b0, b1) in beams.items():
        build = _t(lambda b0=b0: SuspensionModel(tpl, b0), repeat)
        model = SuspensionModel(tpl, b0)
        opp = _t(lambda m=model: kc.opposite_stroke(m, settings), repeat)
        lat = _t(lambda m=model: kc.lateral_force(m, settings), repeat)

        def reuse(m=model, b0=b0, b1=b1):
            for b in (b1, b0):
                m.update(b)
                kc.opposite_stroke(m, settings)
                kc.lateral_force(m, settings)

        reuse_t = [x / 2 for x in _t(reuse, repeat)]

        def fresh(b0=b0):
            m = SuspensionModel(tpl, b0)
            kc.opposite_stroke(m, settings)
            kc.lateral_force(m, settings)

        fresh_t = _t(fresh, repeat)
        ms = 1e3
        fig[f"{kind}_build_ms_min"] = round(min(build) * ms, 2)
        fig[f"{kind}_opposite_41pt_ms_min"] = round(min(opp) * ms, 2)
        fig[f"{kind}_opposite_41pt_ms_median"] = round(statistics.median(opp) * ms, 2)
        fig[f"{kind}_lateral_2cases_ms_min"] = round(min(lat) * ms, 2)
        fig[f"{kind}_evaluation_reuse_ms_min"] = round(min(reuse_t) * ms, 2)
        fig[f"{kind}_evaluation_reuse_ms_median"] = round(statistics.median(reuse_t) * ms, 2)
        fig[f"{kind}_evaluation_build_and_solve_ms_min"] = round(min(fresh_t) * ms, 2)
        fig[f"{kind}_model_retries"] = model.retries
    fig["goal_evaluation_ms"] = 20.0
    return fig


if __name__ == "__main__":
    import json

    print(json.dumps(run(), indent=2))

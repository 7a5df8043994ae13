"""K&C speed: one design evaluation of the baseline lumped model (opposite stroke on the 41-point
grid + the lateral-force test, same and opposite), build and solve timed separately, and with
model reuse (`SuspensionModel.update`). Goal (docs/suspension.md): <= 20 ms per evaluation
on one core. Beams (n = 24): the beam-theory baseline of tests/beam_theory.py with a linear
twist spring as 'eq1' and as a 5-point 'table', and twistbeam.lumped.theory's Wagner beam
(13-point table)."""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))


def run(repeat: int = 15) -> dict:
    from beam_theory import beam_theory_beam

    from twistbeam.design import DESIGN_SPACE
    from twistbeam.lumped.theory import theory_lumped_beam
    from twistbeam.suspension import kc
    from twistbeam.suspension.model import SuspensionModel
    from twistbeam.suspension.template import baseline_template

    tpl = baseline_template()
    settings = kc.KCSettings()
    other = DESIGN_SPACE.from_normalised([0.5, -0.5, -0.5, 0.5])
    beams = {kind: [beam_theory_beam(kind=kind), beam_theory_beam(other, kind=kind)]
             for kind in ("eq1", "table")}
    # the lead's beam-theory model with Wagner's nonlinear twist (13-point table)
    beams["wagner13"] = [theory_lumped_beam(DESIGN_SPACE.baseline()), theory_lumped_beam(other)]
    SuspensionModel(tpl, beams["eq1"][0])  # warm-up (imports)
    fig: dict[str, object] = {"grid_points": len(settings.grid), "n_links": 24,
                              "repeats": repeat}
    models = {kind: SuspensionModel(tpl, b0) for kind, (b0, _) in beams.items()}

    def reuse(kind):
        m = models[kind]
        for b in beams[kind][::-1]:  # another design, then back: both via update()
            m.update(b)
            kc.opposite_stroke(m, settings)
            kc.lateral_force(m, settings)

    def fresh(kind):
        m = SuspensionModel(tpl, beams[kind][0])
        kc.opposite_stroke(m, settings)
        kc.lateral_force(m, settings)

    tasks = {
        "build": lambda k: SuspensionModel(tpl, beams[k][0]),
        "opposite_41pt": lambda k: kc.opposite_stroke(models[k], settings),
        "lateral_2cases": lambda k: kc.lateral_force(models[k], settings),
        "evaluation_reuse": reuse,
        "evaluation_build_and_solve": fresh,
    }
    # kinds interleaved inside every repeat, so that the machine's load (shared cores) biases
    # no kind against another
    times: dict[tuple[str, str], list[float]] = {(k, t): [] for k in beams for t in tasks}
    for _ in range(repeat):
        for task, fn in tasks.items():
            for kind in beams:
                t0 = time.perf_counter()
                fn(kind)
                dt = time.perf_counter() - t0
                times[kind, task].append(dt / 2 if task == "evaluation_reuse" else dt)
    for (kind, task), ts in times.items():
        fig[f"{kind}_{task}_ms_min"] = round(min(ts) * 1e3, 2)
        fig[f"{kind}_{task}_ms_median"] = round(statistics.median(ts) * 1e3, 2)
    for kind, m in models.items():
        fig[f"{kind}_model_retries"] = m.retries
    fig["goal_evaluation_ms"] = 20.0
    return fig


if __name__ == "__main__":
    import json

    print(json.dumps(run(), indent=2))

"""Wall time of the full NSGA-II run (population 50 x 50 generations) on 2 worker processes.

Goal: <= 30 s on 2 cores (the paper: ~26 h with iSIGHT + ADAMS). Case 'lightweight', beam
model the shipped surrogate if there is one, else 'surrogate-theory' (the same surrogate
code trained on beam theory instead of FE; named in the figures), the
Exudyn K&C responses. Also the cost of one evaluation, split into beam model and K&C,
measured in the same run on one process.
"""

from __future__ import annotations

import os
import time

import numpy as np


def _one_eval_costs(beam_fn, responses_fn, n: int = 10) -> dict[str, float]:
    from twistbeam.design import DESIGN_SPACE

    rng = np.random.default_rng(0)
    U = rng.uniform(-1, 1, (n, 4))
    designs = [DESIGN_SPACE.from_normalised(u) for u in U]
    t0 = time.perf_counter()
    beams = [beam_fn(d) for d in designs]
    t1 = time.perf_counter()
    for b in beams:
        responses_fn(b)
    t2 = time.perf_counter()
    return {"beam_model_ms_per_design": 1e3 * (t1 - t0) / n,
            "responses_ms_per_design": 1e3 * (t2 - t1) / n}


def run() -> dict[str, object]:
    from twistbeam.optimise.cases import load_case
    from twistbeam.optimise.models import (
        ModelUnavailableError,
        responses_factory_for,
        surrogate_beam_model,
        surrogate_theory_beam_model,
    )
    from twistbeam.optimise.run import OptimiseSettings, run_optimisation

    case = load_case("lightweight")
    responses_factory = responses_factory_for(case.kc)  # the case's K&C settings, as `run`
    responses_fn = responses_factory()
    try:
        beam_fn, factory, name = surrogate_beam_model(), surrogate_beam_model, "surrogate"
    except ModelUnavailableError:
        beam_fn, factory, name = (surrogate_theory_beam_model(), surrogate_theory_beam_model,
                                  "surrogate-theory")
    costs = _one_eval_costs(beam_fn, responses_fn)
    settings = OptimiseSettings(pop_size=50, n_gen=50, seed=1, processes=2)
    res = run_optimisation(case, factory, responses_factory, settings,
                           beam_model=name, progress=False, ranges=False)
    return {
        "beam_model": name,
        "case": "lightweight",
        "kc_settings": case.kc_overrides,
        "population_x_generations": "50 x 50",
        "processes": 2,
        "cores_on_machine": os.cpu_count(),
        "nsga2_wall_time_s": round(res.ga_time_s, 2),
        "run_wall_time_s": round(res.wall_time_s, 2),
        "evaluations_computed": res.n_evaluations,
        "evaluations_failed": res.n_failed,
        "ms_per_evaluation_wall": round(1e3 * res.ga_time_s / max(res.n_evaluations, 1), 2),
        **{k: round(v, 2) for k, v in costs.items()},
        "goal_s": 30.0,
        "paper_s": 26 * 3600.0,
        "pareto_points": len(res.front),
    }


if __name__ == "__main__":
    import json

    print(json.dumps(run(), indent=2))

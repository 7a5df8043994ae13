"""Layout variables: the cost of one evaluation with the layout changed, and the `axle`
optimisation (section + layout free) at population 100 x 60 generations on 2 processes.

Goals: one evaluation with a changed layout <= 30 ms on one core (beam model + applying the
layout + K&C; the layout is set in the process's multibody model in place, no rebuild);
`axle` 100 x 60 <= 120 s on 2 cores, with the hypervolume of each generation (convergence)
in the figures. Beam model: the shipped surrogate. The K&C settings are the case's (4 mm
stroke grid).
"""

from __future__ import annotations

import os
import statistics
import time

import numpy as np


def _one_eval_with_layout(case, n: int = 20) -> dict[str, float]:
    from twistbeam.optimise.models import responses_factory_for, surrogate_beam_model
    from twistbeam.optimise.problem import Evaluator

    space = case.space()
    ev = Evaluator(surrogate_beam_model(), responses_factory_for(case.kc)(), space)
    rng = np.random.default_rng(0)
    U = rng.uniform(-1, 1, (n + 2, space.n))
    ev(U[0])  # warm-up: first model build records the symbolic functions
    ev(U[1])
    total, beam_t, failed = [], [], []
    for u in U[2:]:
        d, _ = space.split(u)
        t0 = time.perf_counter()
        ev.beam_model(d)
        beam_t.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        raw = ev(u)  # every u has its own layout: set in the built model in place
        dt = time.perf_counter() - t0
        # a layout where a state does not converge is an infeasible design in the
        # optimiser: counted here, not timed. (The abuse states that Newton from the design
        # misses at extreme layouts -- 2 of these 20 -- are now reached by load continuation
        # or reported as a limit point, `abuse_load_factor` < 1: 0 of 20 fail.)
        (total if raw.ok else failed).append(dt)
    # the same section changes with the layout held (only the springs and beam positions
    # change), in the same run, for the ratio
    same = []
    fixed = space.values(U[2])
    lay_idx = [i for i, v in enumerate(space.variables) if v.kind == "layout"]
    for u in U[2:]:
        v = np.array(u, dtype=float)
        v[lay_idx] = np.asarray(space.normalise(fixed))[lay_idx]
        t0 = time.perf_counter()
        ev(v)
        same.append(time.perf_counter() - t0)
    return {"eval_with_layout_ms_median": 1e3 * statistics.median(total),
            "eval_with_layout_ms_mean": 1e3 * statistics.fmean(total),
            "eval_same_layout_ms_median": 1e3 * statistics.median(same[1:]),
            "beam_model_ms_median": 1e3 * statistics.median(beam_t),
            "random_layouts_not_converged": f"{len(failed)} of {len(U) - 2}",
            "load_average": round(os.getloadavg()[0], 2)}


def run() -> dict[str, object]:
    from twistbeam.optimise.cases import load_case
    from twistbeam.optimise.models import responses_factory_for, surrogate_beam_model
    from twistbeam.optimise.report import hv_tail_change
    from twistbeam.optimise.run import OptimiseSettings, run_optimisation

    case = load_case("axle")
    costs = _one_eval_with_layout(case)
    settings = OptimiseSettings(pop_size=100, n_gen=60, seed=1, processes=2)
    res = run_optimisation(case, surrogate_beam_model, responses_factory_for(case.kc),
                           settings, beam_model="surrogate", progress=False, ranges=False,
                           sensitivity=False)
    hv = res.hv_history or []
    return {
        "beam_model": "surrogate",
        "case": "axle",
        "free_variables": len(case.space().names),
        "kc_settings": case.kc_overrides,
        "one_process": {k: round(v, 2) if isinstance(v, float) else v for k, v in costs.items()},
        "one_eval_goal_ms": 30.0,
        "population_x_generations": "100 x 60",
        "processes": 2,
        "cores_on_machine": os.cpu_count(),
        "load_average_at_end": [round(x, 2) for x in os.getloadavg()],
        "nsga2_wall_time_s": round(res.ga_time_s, 2),
        "run_wall_time_s": round(res.wall_time_s, 2),
        "evaluations_computed": res.n_evaluations,
        "evaluations_failed": res.n_failed,
        "ms_per_evaluation_wall": round(1e3 * res.ga_time_s / max(res.n_evaluations, 1), 2),
        "goal_s": 120.0,
        "hv_history": [round(v, 5) for v in hv],
        "hv_last_10pct_change": round(hv_tail_change(hv), 6) if hv else None,
        "pareto_points": len(res.front),
        "best_f2": round(min(e.f2 for e in res.front_evaluations), 4),
        "min_mass_kg": round(min(e.f1 for e in res.front_evaluations), 3),
    }


if __name__ == "__main__":
    import json

    print(json.dumps(run(), indent=2))

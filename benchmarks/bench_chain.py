"""The dedicated chain solver against the Exudyn reference, measured in one run (issue 27).

Figures (milliseconds per design, one process; both solvers interleaved design by design so
that the shared machine's load biases neither; ratios = Exudyn / chain from the same run):
- `evaluation_*`: `evaluate_responses` with the 'lightweight' case's settings (K&C tests and
  the six strength solves), random designs across the bounds, on the shipped surrogate's
  beams (the beam built before the clock starts: the marginal cost of the solver path);
- `rig_*`: the full rig suite (`run_suite`);
- `nsga_*`: a short NSGA-II of the main job's case (population 20 x 5 generations, one
  process), each solver from a cold cache;
- `newton_*`: the chain solver's floor: Newton state-iterations and banded factorizations
  per evaluation, and the cost of one batched residual + tangent of all its states;
- `kc_only_*`: `evaluate_responses` without the strength cases (the K&C tests), so that
  `strength_added_*` = evaluation - K&C only is the strength cases' cost;
- `beam_surrogate_ms_*`: the shipped surrogate's beam (RBF + LumpedBeam + BeamStress), the
  part of the user's evaluation that is not a solve;
- `cli_evaluate_*`: the issue's own measure -- `twistbeam evaluate designs.csv -o out.json
  --case lightweight --processes 1 [--solver exudyn]`, 201 random designs across the bounds
  vs 1 design, marginal cost per design = (t201 - t1) / 200 (subprocesses; start-up and
  imports cancel), in wall time and in the commands' CPU time (`_marginal_cpu_ms`: on a
  shared machine the wall time stretches with the load, the CPU time much less).
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def _designs(n: int, seed: int):
    from twistbeam.design import DESIGN_SPACE

    rng = np.random.default_rng(seed)
    return [DESIGN_SPACE.from_normalised(list(u)) for u in rng.uniform(-1, 1, (n, 4))]


def _per_design(fns: dict, beams: list, repeat: int) -> dict[str, list[float]]:
    times: dict[str, list[float]] = {k: [] for k in fns}
    for _ in range(repeat):
        for b in beams:
            for name, fn in fns.items():
                t0 = time.perf_counter()
                fn(b)
                times[name].append(time.perf_counter() - t0)
    return times


def _cli_evaluate(n_designs: int) -> dict[str, object]:
    """The marginal cost per design of the `evaluate` command, per solver (module doc)."""
    import os
    import resource
    import subprocess
    import tempfile

    rng = np.random.default_rng(201)
    fig: dict[str, object] = {}
    with tempfile.TemporaryDirectory() as tmp:
        files = {}
        for n in (1, n_designs):
            rows = ["units,L_upper,L_lower,T,R"] + [
                "normalised," + ",".join(f"{x:.6f}" for x in u)
                for u in rng.uniform(-1, 1, (n, 4))]
            files[n] = Path(tmp) / f"d{n}.csv"
            files[n].write_text("\n".join(rows) + "\n")
        env = {**os.environ, "PYTHONPATH": str(ROOT)}
        wall: dict[tuple[str, int], float] = {}
        cpu: dict[tuple[str, int], float] = {}
        for n in (1, n_designs):  # solvers interleaved: the load biases neither
            for solver in ("chain", "exudyn"):
                out = Path(tmp) / f"o-{solver}-{n}.json"
                cmd = [sys.executable, "-m", "twistbeam.cli", "evaluate", str(files[n]),
                       "-o", str(out), "--case", "lightweight", "--processes", "1",
                       "--solver", solver]
                r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
                t0 = time.perf_counter()
                subprocess.run(cmd, env=env, check=True, capture_output=True)
                wall[solver, n] = time.perf_counter() - t0
                r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
                cpu[solver, n] = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    for solver in ("chain", "exudyn"):
        fig[f"cli_evaluate_{solver}_marginal_ms"] = round(
            (wall[solver, n_designs] - wall[solver, 1]) / (n_designs - 1) * 1e3, 2)
        fig[f"cli_evaluate_{solver}_1_design_s"] = round(wall[solver, 1], 2)
        # the same marginal in CPU time of the command (user + system): what the command
        # costs, whatever else the shared machine runs (wall time stretches with the load)
        fig[f"cli_evaluate_{solver}_marginal_cpu_ms"] = round(
            (cpu[solver, n_designs] - cpu[solver, 1]) / (n_designs - 1) * 1e3, 2)
    fig["cli_evaluate_designs"] = n_designs
    fig["cli_evaluate_ratio_exudyn_over_chain"] = round(
        fig["cli_evaluate_exudyn_marginal_ms"]  # type: ignore[operator]
        / fig["cli_evaluate_chain_marginal_ms"], 2)
    fig["cli_evaluate_cpu_ratio_exudyn_over_chain"] = round(
        fig["cli_evaluate_exudyn_marginal_cpu_ms"]  # type: ignore[operator]
        / fig["cli_evaluate_chain_marginal_cpu_ms"], 2)
    return fig


def _nsga(solver: str) -> tuple[float, int]:
    from twistbeam.optimise.cases import load_case
    from twistbeam.optimise.models import responses_factory_for, surrogate_beam_model
    from twistbeam.optimise.run import OptimiseSettings, run_optimisation

    case = load_case("lightweight")
    kc = case.kc.model_copy(update={"solver": solver})
    settings = OptimiseSettings(pop_size=20, n_gen=5, seed=1, processes=1)
    t0 = time.perf_counter()
    res = run_optimisation(case, surrogate_beam_model, responses_factory_for(kc), settings,
                           beam_model="surrogate", progress=False, ranges=False)
    return time.perf_counter() - t0, res.n_evaluations


def run(n_designs: int = 12, repeat: int = 2, n_rig: int = 4, n_cli: int = 201
        ) -> dict[str, object]:
    from twistbeam.optimise.cases import load_case
    from twistbeam.optimise.models import surrogate_beam_model
    from twistbeam.suspension import evaluation
    from twistbeam.suspension.chain_solver import ChainSuspension
    from twistbeam.suspension.load_cases import resolve_load_cases
    from twistbeam.suspension.rig import run_suite
    from twistbeam.suspension.template import baseline_template

    tpl = baseline_template()
    case_kc = load_case("lightweight").kc
    beam_fn = surrogate_beam_model()
    designs = _designs(n_designs, 27)
    beam_fn(designs[0])
    beam_t = []
    for d in designs:
        t0 = time.perf_counter()
        beam_fn(d)
        beam_t.append(time.perf_counter() - t0)
    beams = [beam_fn(d) for d in designs]
    settings = {s: case_kc.model_copy(update={"solver": s}) for s in ("chain", "exudyn")}
    kc_only = {s: st.model_copy(update={"strength": None}) for s, st in settings.items()}
    for s in settings:  # warm-up: imports, the per-process model
        evaluation.evaluate_responses(beams[0], tpl, settings[s])
        evaluation.evaluate_responses(beams[0], tpl, kc_only[s])
    ev = _per_design({s: (lambda b, st=st: evaluation.evaluate_responses(b, tpl, st))
                      for s, st in settings.items()}, beams, repeat)
    ev_kc = _per_design({s: (lambda b, st=st: evaluation.evaluate_responses(b, tpl, st))
                         for s, st in kc_only.items()}, beams, repeat)
    rig = _per_design({s: (lambda b, st=st: run_suite(b, tpl, st))
                       for s, st in settings.items()}, beams[:n_rig], 1)
    fig: dict[str, object] = {"designs": n_designs, "repeats": repeat, "rig_designs": n_rig,
                              "case": "lightweight: K&C + 6 strength solves"
                              + (" + fatigue" if case_kc.fatigue is not None else "")
                              + (" + buckling" if case_kc.buckling else "")
                              + (" + abuse" if case_kc.abuse is not None else "")}
    fig["beam_surrogate_ms_median"] = round(statistics.median(beam_t) * 1e3, 2)
    for label, times in (("evaluation", ev), ("kc_only", ev_kc), ("rig", rig)):
        for s, ts in times.items():
            fig[f"{label}_{s}_ms_median"] = round(statistics.median(ts) * 1e3, 2)
            fig[f"{label}_{s}_ms_min"] = round(min(ts) * 1e3, 2)
        fig[f"{label}_ratio_exudyn_over_chain"] = round(
            statistics.median(times["exudyn"]) / statistics.median(times["chain"]), 2)
    for s in settings:
        fig[f"strength_added_{s}_ms"] = round(
            fig[f"evaluation_{s}_ms_median"] - fig[f"kc_only_{s}_ms_median"], 2)  # type: ignore[operator]
    # the floor: Newton work per evaluation and the cost of one batched step
    m = ChainSuspension(tpl, beams[0], contact_drop=case_kc.contact_drop)
    cases = resolve_load_cases(case_kc.strength, tpl.strength)
    paths = evaluation.evaluation_paths(case_kc, cases, tpl)
    for b in beams:
        m.update(b)
        m.prefetch(paths)
    fig["newton_state_iterations_per_evaluation"] = round(m.newton_iterations / len(beams), 1)
    fig["newton_factorizations_per_evaluation"] = round(m.factorizations / len(beams), 1)
    fig["newton_states_per_evaluation"] = len(m._cache)
    states = list(m._cache.values())
    X = np.array([s[0] for s in states])
    R = np.array([s[1] for s in states])
    lam = np.array([s[2] for s in states])
    mu = np.array([s[3] for s in states])
    keys = list(m._cache)
    tg = np.array([k[0] for k in keys])
    ld = np.array([k[1] for k in keys]).reshape(len(keys), 2, 3, 3)
    # the whole Newton run of the evaluation's states: compiled (`newton_states`, what the
    # solver runs) against the same algorithm batched in numpy (`_newton_batched`), CPU time
    for name, run in (("compiled", m._newton_compiled), ("batched", m._newton_batched)):
        reps = []
        for _ in range(5):
            t0 = time.process_time()
            run(tg, ld, "bench")
            reps.append(time.process_time() - t0)
        fig[f"newton_{name}_run_ms_per_evaluation"] = round(statistics.median(reps) * 1e3, 2)
    fig["newton_ratio_batched_over_compiled"] = round(
        fig["newton_batched_run_ms_per_evaluation"]  # type: ignore[operator]
        / fig["newton_compiled_run_ms_per_evaluation"], 2)
    reps = []
    for _ in range(10):
        t0 = time.perf_counter()
        m._residual(X, R, lam, mu, tg, ld, True)
        reps.append(time.perf_counter() - t0)
    fig["newton_batched_residual_and_tangent_ms"] = round(statistics.median(reps) * 1e3, 2)
    reps = []
    for _ in range(10):
        t0 = time.perf_counter()
        m._residual(X, R, lam, mu, tg, ld, False)
        reps.append(time.perf_counter() - t0)
    fig["newton_batched_residual_ms"] = round(statistics.median(reps) * 1e3, 2)
    from scipy.linalg import lapack

    AB = m._residual(X[:1], R[:1], lam[:1], mu[:1], tg[:1], ld[:1], True)[3][0]
    rhs = np.ones(m.N)
    lu_t, sv_t = [], []
    for _ in range(20):
        t0 = time.perf_counter()
        lu, piv, _ = lapack.dgbtrf(AB.copy(), m.kl, m.ku)
        t1 = time.perf_counter()
        lapack.dgbtrs(lu, m.kl, m.ku, rhs, piv)
        t2 = time.perf_counter()
        lu_t.append(t1 - t0)
        sv_t.append(t2 - t1)
    fig["newton_unknowns"] = m.N
    fig["newton_banded_lu_ms"] = round(statistics.median(lu_t) * 1e3, 3)
    fig["newton_banded_solve_ms"] = round(statistics.median(sv_t) * 1e3, 3)
    # the floor of one evaluation: every state-iteration pays its share of a batched
    # residual and a back-substitution, every factorization its share of a batched tangent
    # and a banded LU (the Python loop around them is what the measured figure adds)
    n_st = len(states)
    res_st = fig["newton_batched_residual_ms"] / n_st  # type: ignore[operator]
    tan_st = (fig["newton_batched_residual_and_tangent_ms"]  # type: ignore[operator]
              - fig["newton_batched_residual_ms"]) / n_st
    floor = (fig["newton_state_iterations_per_evaluation"]  # type: ignore[operator]
             * (res_st + fig["newton_banded_solve_ms"])
             + fig["newton_factorizations_per_evaluation"]  # type: ignore[operator]
             * (tan_st + fig["newton_banded_lu_ms"]))
    fig["newton_floor_ms_per_evaluation"] = round(floor, 2)
    fig["evaluation_chain_over_floor"] = round(
        fig["evaluation_chain_ms_median"] / floor, 2)  # type: ignore[operator]
    for s in ("chain", "exudyn"):
        wall, n = _nsga(s)
        fig[f"nsga_20x5_{s}_s"] = round(wall, 2)
        fig[f"nsga_20x5_{s}_evaluations"] = n
    fig["nsga_ratio_exudyn_over_chain"] = round(fig["nsga_20x5_exudyn_s"]  # type: ignore[operator]
                                                / fig["nsga_20x5_chain_s"], 2)
    fig.update(_cli_evaluate(n_cli))
    fig["goal_evaluation_ms"] = 10.0
    fig["goal_rig_ms"] = 20.0
    return fig


if __name__ == "__main__":
    import json

    print(json.dumps(run(), indent=2))

"""Where the rig suite's and the `axle` case's time goes (docs/performance.md section 11): CPU
time per design by stage, the rig suite test by test, and the Newton work.

- `rig`: `run_suite` of the chain solver on random designs (the shipped surrogate's beams,
  built before the clock; the 'lightweight' case's K&C settings, baseline car): stages timed
  by wrapping the functions that do them (`time.process_time`, ~1 us per call added);
  each test alone (its own Newton batch on a fresh design cache) beside the whole suite (one
  batch, `prefetch`); states, state-iterations and banded factorizations per suite;
- `axle`: one evaluation of the `axle` case (section + layout variables; the case's settings,
  buckling and abuse on) by stage, and the same designs with the layout held at the
  vehicle's own (the template object reused), so that the difference is what a layout
  design costs beyond a section design.

CPU time of this process, so the figures stretch less with the shared machine's load than wall
times, but they still do (caches, a second thread on the core): ratios between stages of one
run are the firm figures. `--cprofile` adds the 25 largest cumulative entries of cProfile
(which inflates every Python call alike). `--nsga` adds a short NSGA-II of the `axle` case
(100 x 6, 2 processes) with the workers' chunks timed: how busy the workers are between the
generations' barriers (~1 min on a quiet machine).

    python benchmarks/profile_rig.py [n_designs] [--cprofile] [--nsga]
"""

from __future__ import annotations

import json
import os
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


class Stages:
    """CPU time per label of the wrapped callables (nested labels are timed inside their
    parents: a parent's figure includes its children's)."""

    def __init__(self) -> None:
        self.cpu: dict[str, float] = {}
        self._undo: list[tuple[object, str, object]] = []

    def wrap(self, owner: object, name: str, label: str) -> None:
        f = getattr(owner, name)

        def timed(*a, **k):
            t0 = time.process_time()
            try:
                return f(*a, **k)
            finally:
                self.cpu[label] = self.cpu.get(label, 0.0) + time.process_time() - t0

        self._undo.append((owner, name, f))
        setattr(owner, name, timed)

    def restore(self) -> None:
        for owner, name, f in reversed(self._undo):
            setattr(owner, name, f)
        self._undo.clear()

    def per_design(self, n: int) -> dict[str, float]:
        return {k: round(v / n * 1e3, 3) for k, v in self.cpu.items()}


def _cpu_ms(fn: Callable[[], object], repeat: int = 3) -> float:
    ts = []
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        ts.append(time.process_time() - t0)
    return statistics.median(ts) * 1e3


def _newton_stages(st: Stages) -> None:
    from twistbeam.suspension import chain_solver as cs

    C = cs.ChainSuspension
    st.wrap(C, "_setup", "model set-up per design (ChainSuspension._setup)")
    st.wrap(C, "_pack_ground", "  of which ground springs packed (_pack_ground)")
    st.wrap(C, "_layout_maps", "  of which band index maps (_layout_maps)")
    st.wrap(C, "_design_factor", "  of which the design tangent's LU (_design_factor)")
    st.wrap(C, "_newton", "Newton (ChainSuspension._newton)")
    st.wrap(cs.kernels, "newton_linear_step", "  banded LU + back-substitution (compiled)")
    st.wrap(C, "_residual", "  residual + tangent assembly (_residual)")
    st.wrap(C, "_tangent", "    of which tangents (_tangent)")
    st.wrap(C, "_apply", "  increments applied (_apply, exp_so3)")
    st.wrap(C, "_hinges", "hinge kernel calls (in residual and the states' read-out)")
    st.wrap(C, "solve", "test solves reading the design's states (solve)")


def profile_rig(n: int) -> dict[str, object]:
    from twistbeam.design import DESIGN_SPACE
    from twistbeam.optimise.cases import load_case
    from twistbeam.optimise.models import surrogate_beam_model
    from twistbeam.suspension import kc, rig
    from twistbeam.suspension.chain_solver import ChainSuspension
    from twistbeam.suspension.template import baseline_template

    tpl = baseline_template()
    k = load_case("lightweight").kc
    fn = surrogate_beam_model()
    rng = np.random.default_rng(27)
    beams = [fn(DESIGN_SPACE.from_normalised(list(u))) for u in rng.uniform(-1, 1, (n, 4))]
    rig.run_suite(beams[0], tpl, k)  # imports, the process's model, numba's cache
    t0 = time.process_time()
    for b in beams:
        rig.run_suite(b, tpl, k)
    total = (time.process_time() - t0) / n * 1e3
    st = Stages()
    _newton_stages(st)
    st.wrap(rig, "_model_for", "model from the process's cache + update (rig._model_for)")
    st.wrap(kc, "_curves", "wheel curves from the solved states (_curves)")
    st.wrap(rig, "_curves", "wheel curves from the solved states (_curves)")
    for name in ("parallel_metrics", "opposite_metrics", "single_metrics", "force_metrics",
                 "lateral_rig_metrics"):
        st.wrap(rig, name, "metrics from the curves (gradient fits, secants)")
    st.wrap(rig, "RigMetrics", "metrics record (pydantic)")
    t0 = time.process_time()
    for b in beams:
        rig.run_suite(b, tpl, k)
    wrapped = (time.process_time() - t0) / n * 1e3
    st.restore()
    m = ChainSuspension(tpl, beams[0], contact_drop=k.contact_drop)
    for b in beams:
        m.update(b)
        m.prefetch(rig.suite_paths(k))
    work = {"states": len(m._cache), "state_iterations": round(m.newton_iterations / n, 1),
            "banded_factorizations": round(m.factorizations / n, 1)}
    # each test alone: its own Newton batch from a fresh design cache (`update`)
    tests: dict[str, Callable[[], object]] = {
        "parallel travel": lambda: kc.parallel_stroke(m, k),
        "opposite travel": lambda: kc.opposite_stroke(m, k),
        "single-wheel travel": lambda: rig.single_wheel_travel(m, k),
        "lateral force (same, opposite)": lambda: kc.lateral_force(m, k),
        **{f"{t} ({k.force_points} steps)": (lambda t=t: rig.force_test(m, t, k))
           for t in rig.FORCE_TESTS}}
    alone: dict[str, float] = {}
    for name, f in tests.items():
        ts = []
        for b in beams:
            m.update(b)
            t0 = time.process_time()
            f()
            ts.append(time.process_time() - t0)
        alone[name] = round(statistics.median(ts) * 1e3, 3)
    out: dict[str, object] = {
        "designs": n, "suite_cpu_ms_per_design": round(total, 3),
        "suite_cpu_ms_per_design_wrapped": round(wrapped, 3),
        "stages_cpu_ms_per_design": st.per_design(n), "newton_work_per_suite": work,
        "tests_alone_cpu_ms": alone,
        "tests_alone_sum_ms": round(sum(alone.values()), 3),
        "grid_points": len(k.grid), "stroke_step_mm": k.stroke_step * 1e3}
    return out


def profile_axle(n: int) -> dict[str, object]:
    from twistbeam.optimise import models
    from twistbeam.optimise.cases import load_case
    from twistbeam.optimise.models import responses_factory_for, surrogate_beam_model
    from twistbeam.optimise.problem import Evaluator
    from twistbeam.suspension import evaluation as ev_mod
    from twistbeam.suspension import model_cache

    case = load_case("axle")
    space = case.space()
    rng = np.random.default_rng(0)
    U = rng.uniform(-1, 1, (n + 2, space.n))
    st = Stages()
    beam_fn = surrogate_beam_model()

    def beam(d):
        t0 = time.process_time()
        try:
            return beam_fn(d)
        finally:
            st.cpu["surrogate beam"] = st.cpu.get("surrogate beam", 0.0) \
                + time.process_time() - t0

    ev = Evaluator(beam, responses_factory_for(case.kc)(), space)
    ev(U[0])
    ev(U[1])
    _newton_stages(st)
    st.wrap(models, "apply_layout", "layout applied to the vehicle (apply_layout)")
    st.wrap(ev_mod, "_cached_model", "model from the process's cache + update")
    st.wrap(model_cache, "content_hash", "  of which the slot's key (hash)")
    st.wrap(ev_mod, "evaluation_paths", "the evaluation's state list")
    st.wrap(ev_mod, "stress_responses", "stress recovery")
    st.wrap(ev_mod, "fatigue_result", "fatigue")
    st.wrap(ev_mod, "buckling_responses", "buckling")
    st.wrap(ev_mod, "abuse_responses", "abuse")
    out: dict[str, object] = {"designs": n}

    def section_only(u) -> bool:
        # the same section design in the vehicle as it is: no layout applied, the template
        # object the same for every design (what a section design costs)
        design, _ = space.split(list(u))
        try:
            ev.responses_model(beam(design))
        except Exception:  # a state that does not converge: an infeasible design, as in
            return False   # the Evaluator
        return True

    for label, run in (("own_layout", lambda u: ev(u).ok), ("layout_held", section_only)):
        st.cpu.clear()
        ok = 0
        t0 = time.process_time()
        for u in U[2:]:
            ok += bool(run(u))
        total = (time.process_time() - t0) / n * 1e3
        out[label] = {"cpu_ms_per_evaluation": round(total, 3), "converged": f"{ok} of {n}",
                      "stages_cpu_ms": st.per_design(n)}
    st.restore()
    return out


_CHUNKS: list = []  # (the original chunk function, the log path) while `nsga_occupancy` runs


def _timed_chunk(task):
    orig, log = _CHUNKS
    c0, w0 = time.process_time(), time.time()
    out = orig(task)
    with open(log, "a") as f:  # one line per chunk, appended by whichever worker
        f.write(json.dumps({"cpu": time.process_time() - c0, "t0": w0, "t1": time.time(),
                            "n": len(task[3])}) + "\n")
    return out


def nsga_occupancy(pop: int = 100, gens: int = 6) -> dict[str, object]:
    """A short NSGA-II of the `axle` case on 2 processes with every chunk's CPU and wall
    span logged by the (forked) workers: how busy the workers were per generation."""
    import tempfile

    from twistbeam.optimise import problem
    from twistbeam.optimise.cases import load_case
    from twistbeam.optimise.models import responses_factory_for, surrogate_beam_model
    from twistbeam.optimise.run import OptimiseSettings, run_optimisation

    log = Path(tempfile.mkdtemp()) / "chunks.jsonl"
    _CHUNKS[:] = [orig := problem._eval_chunk, log]
    # module-level (the pool pickles it by name), set before the pool forks: the workers
    # inherit the log's path
    problem._eval_chunk = _timed_chunk
    try:
        case = load_case("axle")
        c0 = time.process_time()
        res = run_optimisation(case, surrogate_beam_model, responses_factory_for(case.kc),
                               OptimiseSettings(pop_size=pop, n_gen=gens, seed=1, processes=2),
                               beam_model="surrogate", progress=False, ranges=False,
                               sensitivity=False)
        main_cpu = time.process_time() - c0
    finally:
        problem._eval_chunk = orig
    rows = sorted((json.loads(line) for line in log.read_text().splitlines()),
                  key=lambda r: r["t0"])
    gen_rows: list[list[dict]] = [[rows[0]]]
    for r in rows[1:]:  # a chunk starting after every chunk so far ended: a new generation
        cur = gen_rows[-1]
        if r["t0"] > max(c["t1"] for c in cur) - 1e-3 and sum(c["n"] for c in cur) >= pop // 2:
            gen_rows.append([r])
        else:
            cur.append(r)
    occ = [sum(c["t1"] - c["t0"] for c in g)
           / (2 * (max(c["t1"] for c in g) - min(c["t0"] for c in g))) for g in gen_rows]
    span = sum(max(c["t1"] for c in g) - min(c["t0"] for c in g) for g in gen_rows)
    return {"population_x_generations": f"{pop} x {gens}", "evaluations": res.n_evaluations,
            "ga_wall_s": round(res.ga_time_s, 2), "main_process_cpu_s": round(main_cpu, 2),
            "worker_cpu_ms_per_evaluation": round(
                sum(r["cpu"] for r in rows) / sum(r["n"] for r in rows) * 1e3, 2),
            "worker_occupancy_per_batch": [round(o, 3) for o in occ],
            "worker_occupancy": round(sum(c["t1"] - c["t0"] for c in rows) / (2 * span), 3)}


def main(argv: list[str]) -> int:
    n = int(next((a for a in argv if a.isdigit()), "12"))
    figures = {"load_average_1min_before": round(os.getloadavg()[0], 2),
               "rig": profile_rig(n), "axle": profile_axle(max(n, 20))}
    if "--nsga" in argv:
        figures["axle_nsga_occupancy"] = nsga_occupancy()
    figures["load_average_1min_after"] = round(os.getloadavg()[0], 2)
    print(json.dumps(figures, indent=2))
    if "--cprofile" in argv:
        import cProfile
        import pstats

        from twistbeam.design import DESIGN_SPACE
        from twistbeam.optimise.cases import load_case
        from twistbeam.optimise.models import surrogate_beam_model
        from twistbeam.suspension.rig import run_suite
        from twistbeam.suspension.template import baseline_template

        tpl, k = baseline_template(), load_case("lightweight").kc
        fn = surrogate_beam_model()
        beams = [fn(DESIGN_SPACE.from_normalised(list(u)))
                 for u in np.random.default_rng(27).uniform(-1, 1, (n, 4))]
        run_suite(beams[0], tpl, k)
        pr = cProfile.Profile()
        pr.enable()
        for b in beams:
            run_suite(b, tpl, k)
        pr.disable()
        pstats.Stats(pr).sort_stats("cumulative").print_stats(25)
    from twistbeam.io import atomic_write_json

    atomic_write_json(ROOT / "benchmarks" / "results" / "profile_rig.json", figures)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))

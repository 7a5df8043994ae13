"""Own-FE verification of the picks A, B, C of a finished `twistbeam optimise` run, from its
picks.json: the `--verify` check (`twistbeam.optimise.verify.fe_evaluate` and
`verification_row`, the same functions on the same inputs) without re-running NSGA-II. For
runs whose journal (evaluations.jsonl) is gone, e.g. docs/results/axle_margins.

    PYTHONPATH=. python benchmarks/verify_run_picks.py RUN_DIR --case axle [--out FILE]

Per pick: the normalised design vector of the run's space (section and free layout
variables; the vehicle's layout for the rest) is rebuilt from picks.json; the lumped beam is
identified from the design's own nonlinear FE (minutes per design, cached by FE) and
evaluated with the case's K&C settings at the pick's layout, fatigue hot spots from its own
junction FE as `--verify` does (`WeldToeHotSpots("fe")`); the constraints are checked
against their nominal bounds. The run's own values are the picks.json responses (the
surrogate's). Resumable: the raw FE evaluations are journalled in RUN_DIR/verify.jsonl.
Writes FILE (default RUN_DIR/verification.json).
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def main() -> None:
    from twistbeam.cli.vehicle_cmd import vehicle_models
    from twistbeam.io import atomic_write_json
    from twistbeam.optimise.cases import load_case
    from twistbeam.optimise.margins import errors_for
    from twistbeam.optimise.models import responses_factory_for
    from twistbeam.optimise.problem import RawEvaluation, score
    from twistbeam.optimise.verify import fe_evaluate, verification_row
    from twistbeam.surrogate.hot_spot import WeldToeHotSpots
    from twistbeam.suspension.layout import layout_of

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("--case", required=True, help="the run's case (name or file)")
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--processes", type=int, default=1)
    a = ap.parse_args()
    picks = json.loads((a.run_dir / "picks.json").read_text())
    study = load_case(a.case)
    vm = vehicle_models(None, None)
    space = study.space(layout_of(vm.vehicle))
    base = next(p for p in picks if p["design"] == "baseline")
    case = study.resolve(base["responses"], errors_for(vm.surrogate().id))
    labels = [p["design"] for p in picks if p["design"] != "baseline"]
    evals = {}
    for p in picks:
        if p["design"] == "baseline":
            continue
        values = {n: p[f"{n}_mm"] for n in ("L_upper", "L_lower", "T", "R")}
        values.update(p.get("layout", {}))
        u = space.normalise({n: values[n] for n in space.names})
        evals[p["design"]] = score(RawEvaluation(u, p["f1_mass_kg"], p["responses"]), case,
                                   space)
    fe_responses = responses_factory_for(study.kc, vm.kc_vehicle, WeldToeHotSpots("fe"))
    t0 = time.process_time()
    w0 = time.perf_counter()
    raws = fe_evaluate(space, [evals[k].u for k in labels], vm.beam_factory("fe"),
                       fe_responses, processes=a.processes,
                       cache_file=a.run_dir / "verify.jsonl")
    rows = [verification_row(k, evals[k], raw, case, space)
            for k, raw in zip(labels, raws, strict=True)]
    out = {"machine": platform.node(), "run": str(a.run_dir), "case": a.case,
           "wall_time_s": time.perf_counter() - w0,
           "cpu_time_s (this process; FE runs in ccx child processes)":
               time.process_time() - t0,
           "picks": rows}
    dest = a.out or a.run_dir / "verification.json"
    atomic_write_json(dest, out)
    for r in rows:
        print(r["design"], r["status"], r.get("error") or "")
        for c in r["constraints"]:
            print(f"  {c['bound']}: model {c['model']:.5g}, own FE {c['fe']:.5g}, "
                  f"FE margin {c['fe_margin']:.4g}, ok {c['ok']}")
    print(f"written {dest}")


if __name__ == "__main__":
    main()

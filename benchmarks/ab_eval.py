"""A/B of two checkouts on the in-process evaluation (no CLI, no BLAS pinning, no journal):
the `lightweight` case's evaluation of random section designs and the `axle` case's of random
section + layout designs, through `twistbeam.optimise.problem.Evaluator` with the shipped
surrogate, CPU time per evaluation (`time.process_time`), median over the designs; the
checkouts alternate `rounds` times, each in its own process. Lighter than `ab_cpu.py` (two
tasks, no Exudyn). Not part of `make bench` (no bench_ prefix).

    python benchmarks/ab_eval.py A_ROOT B_ROOT [--rounds 2] [--designs 30]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

WORKER = r"""
import json, statistics, sys, time
import numpy as np
from twistbeam.optimise.cases import load_case
from twistbeam.optimise.models import responses_factory_for, surrogate_beam_model
from twistbeam.optimise.problem import Evaluator
n = int(sys.argv[1])
rng = np.random.default_rng(0)
axle = load_case("axle")
space = axle.space()
tasks = {"lightweight": (Evaluator(surrogate_beam_model(),
                                   responses_factory_for(load_case("lightweight").kc)()),
                         rng.uniform(-1, 1, (n + 2, 4))),
         "axle": (Evaluator(surrogate_beam_model(), responses_factory_for(axle.kc)(), space),
                  rng.uniform(-1, 1, (n + 2, space.n)))}
for ev, U in tasks.values():  # warm-up: first-use costs (models, caches)
    ev(U[0]), ev(U[1])
out = {k: [] for k in tasks}
for i in range(2, n + 2):
    for k, (ev, U) in tasks.items():
        t = time.process_time()
        ev(U[i])
        out[k].append((time.process_time() - t) * 1e3)
print(json.dumps({k: statistics.median(v) for k, v in out.items()}))
"""


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("a", type=Path)
    ap.add_argument("b", type=Path)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--designs", type=int, default=30)
    args = ap.parse_args(argv)
    res: dict[str, list[dict[str, float]]] = {"a": [], "b": []}
    loads = []
    for _ in range(args.rounds):
        for side, root in (("a", args.a.resolve()), ("b", args.b.resolve())):
            env = dict(os.environ, PYTHONPATH=str(root), OMP_NUM_THREADS="1")
            out = subprocess.run([sys.executable, "-c", WORKER, str(args.designs)], cwd=root,
                                 env=env, capture_output=True, text=True, check=True).stdout
            res[side].append(json.loads(out.strip().splitlines()[-1]))
            loads.append(round(os.getloadavg()[0], 2))
    print(f"CPU ms per evaluation, median of {args.designs} designs x {args.rounds} rounds")
    for k in res["a"][0]:
        a = statistics.median(r[k] for r in res["a"])
        b = statistics.median(r[k] for r in res["b"])
        print(f"  {k:12s} A {a:7.2f}  B {b:7.2f}  A/B {a / b:5.2f}")
    print(f"load average (1 min) after each run: {loads}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))

"""A/B CPU cost of the buckling and abuse evaluation in two checkouts of twistbeam, on a shared
machine: bench_stability's four settings (strength only, + buckling, + abuse, + both) per
design in CPU time of the process (`time.process_time`, so other jobs on the machine bias
neither side), each checkout in its own process, the checkouts alternating `rounds` times;
medians over designs and rounds, and the ratios B / A. Not part of `make bench` (no bench_
prefix): bench_stability gives the idle machine's wall-time figures.

    python benchmarks/ab_stability.py A_ROOT B_ROOT [--rounds 3] [--designs 8] [--out FILE]
        [--blas-default]

A_ROOT, B_ROOT: checkouts (e.g. `git archive c50e558 | tar -x -C /tmp/ref` and this one).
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
import json, sys, time
import numpy as np
from twistbeam.design import DESIGN_SPACE
from twistbeam.surrogate.model import load_shipped
from twistbeam.suspension import evaluation, kc
from twistbeam.suspension.abuse_cases import AbuseLoadCases
n, repeat = int(sys.argv[1]), int(sys.argv[2])
sur = load_shipped()
rng = np.random.default_rng(0)
beams = []
for _ in range(4 * n):
    try:
        beams.append(sur.predict(DESIGN_SPACE.from_normalised(rng.random(4), enforce=False)))
    except Exception:
        continue
    if len(beams) == n:
        break
S = {"strength": kc.KCSettings(stroke_step=0.004),
     "buckling": kc.KCSettings(stroke_step=0.004, buckling=True),
     "abuse": kc.KCSettings(stroke_step=0.004, abuse=AbuseLoadCases()),
     "both": kc.KCSettings(stroke_step=0.004, buckling=True, abuse=AbuseLoadCases())}
evaluation.evaluate_responses(beams[0], settings=S["both"])
out = {k: [] for k in S}
for b in beams:
    for k, s in S.items():
        best = []
        for _ in range(repeat):
            t = time.process_time()
            evaluation.evaluate_responses(b, settings=s)
            best.append(time.process_time() - t)
        out[k].append(min(best))
print(json.dumps(out))
"""


def _run(root: Path, designs: int, repeat: int, pinned: bool = True) -> dict[str, list[float]]:
    env = dict(os.environ, PYTHONPATH=str(root))
    if pinned:  # one BLAS thread, as every evaluation (`twistbeam.executor.pinned_blas`)
        env.update(OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    r = subprocess.run([sys.executable, "-c", WORKER, str(designs), str(repeat)], cwd=root,
                       env=env, capture_output=True, text=True, check=True)
    return json.loads(r.stdout.strip().splitlines()[-1])


def added_summary(runs: dict[str, dict[str, list[float]]], sides: tuple[str, str],
                  parts: tuple[str, ...]) -> dict[str, object]:
    """Per side: the median strength-only time [ms] and, per part, the median over designs
    of (time with the part - strength-only time) [ms]; then each figure's ratio of the
    second side over the first. `runs[side][part]`: seconds per design, in design order."""
    out: dict[str, object] = {}
    for side in sides:
        t = runs[side]
        out[side] = {"strength_ms": 1e3 * statistics.median(t["strength"]), **{
            f"{k}_added_ms": 1e3 * statistics.median(
                x - s for x, s in zip(t[k], t["strength"], strict=True)) for k in parts}}
    a, b = sides
    for k in ("strength_ms", *(f"{p}_added_ms" for p in parts)):
        out[f"ratio {b}/{a} {k}"] = out[b][k] / out[a][k]  # type: ignore[index]
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("a", type=Path)
    ap.add_argument("b", type=Path)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--designs", type=int, default=8)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--blas-default", action="store_true",
                    help="leave the BLAS pools at their default size (as `make bench` ran "
                    "before it pinned them): the process's CPU time then includes the "
                    "second BLAS thread's")
    a = ap.parse_args()
    runs: dict[str, dict[str, list[float]]] = {"A": {}, "B": {}}
    loads = []
    for _ in range(a.rounds):
        for side, root in (("A", a.a), ("B", a.b)):
            loads.append(os.getloadavg()[0])
            for k, v in _run(root.resolve(), a.designs, a.repeat,
                             pinned=not a.blas_default).items():
                runs[side].setdefault(k, []).extend(v)
    res: dict[str, object] = {"A": str(a.a), "B": str(a.b), "rounds": a.rounds,
                              "blas": "default" if a.blas_default else "pinned to 1",
                              "designs": a.designs, "load_average_1min": loads}
    res.update(added_summary(runs, ("A", "B"), ("buckling", "abuse", "both")))
    print(json.dumps(res, indent=2))
    if a.out is not None:
        a.out.write_text(json.dumps(res, indent=2) + "\n")


if __name__ == "__main__":
    main()

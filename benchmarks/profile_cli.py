"""Where `twistbeam evaluate designs.csv -o out.json --case lightweight --processes 1` spends
its time per design (docs/performance.md section 13): the command run in this process under
cProfile with a CPU-time clock, once with 1 random design and once with N, and each stage's
cumulative CPU time (N minus 1) / (N - 1). cProfile inflates Python-heavy code (~2x): read
the shares, and take absolute figures from `benchmarks/ab_cli.py`. Not part of `make bench`.

    python benchmarks/profile_cli.py [N]
"""

from __future__ import annotations

import cProfile
import pstats
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

# stage -> (file fragment, function name): the function's cumulative time
STAGES = {
    "command total": ("optimise_cmd.py", "evaluate"),
    "surrogate beam (predict)": ("surrogate/model.py", "predict"),
    "evaluate_responses": ("evaluation.py", "evaluate_responses"),
    "  Newton run (prefetch)": ("chain_solver.py", "prefetch"),
    "    compiled kernel": ("chain_kernels.py", "newton_states"),
    "  set-up per design (update)": ("model_cache.py", "cached_model"),
    "  strength cases (stress recovery)": ("suspension/stress.py", "stress_responses"),
    "  fatigue": ("suspension/fatigue.py", "fatigue_result"),
    "    weld end loads (end springs' PCHIP)": ("weld_hotspot.py", "end_loads"),
    "  weld-toe hot-spot provider": ("hot_spot.py", "__call__"),
    "  abuse cases": ("abuse.py", "abuse_responses"),
    "  buckling": ("buckling.py", "buckling_responses"),
    "  K&C opposite stroke": ("kc.py", "opposite_stroke"),
    "  K&C lateral force": ("kc.py", "lateral_force"),
    "  K&C metrics": ("kc.py", "responses_from"),
    "BLAS pinning per task": ("executor.py", "pinned_blas"),
    "journal append": ("problem.py", "append_journal"),
    "output write": ("batch.py", "write_batch"),
}


def _profile(csv: Path, out: Path) -> dict:
    from twistbeam.cli import main

    argv = sys.argv
    sys.argv = ["twistbeam", "evaluate", str(csv), "-o", str(out), "--case", "lightweight",
                "--processes", "1"]
    prof = cProfile.Profile(time.process_time)
    prof.enable()
    try:
        main()
    except SystemExit:
        pass
    finally:
        prof.disable()
        sys.argv = argv
    return pstats.Stats(prof).stats  # type: ignore[attr-defined]


def _stage(stats: dict, frag: str, name: str) -> float:
    return max([v[3] for (f, _, fn), v in stats.items() if fn == name and frag in f] or [0.0])


def main(n: int = 201) -> None:
    rng = np.random.default_rng(201)
    with tempfile.TemporaryDirectory() as tmp:
        runs = []
        # a first run of 1 design, not counted, pays the one-off costs (imports, the
        # surrogate's read, the kernels' cache); then 1 and n designs
        for k in (1, 1, n):
            csv = Path(tmp) / f"d{k}.csv"
            rows = ["units,L_upper,L_lower,T,R"] + [
                "normalised," + ",".join(f"{x:.6f}" for x in u)
                for u in rng.uniform(-1, 1, (k, 4))]
            csv.write_text("\n".join(rows) + "\n")
            runs.append(_profile(csv, Path(tmp) / f"out{len(runs)}.json"))
        runs = runs[1:]
    print(f"profiled CPU ms per design ({n} vs 1 designs, cProfile-inflated)")
    for stage, (frag, name) in STAGES.items():
        d = (_stage(runs[1], frag, name) - _stage(runs[0], frag, name)) / (n - 1)
        print(f"  {stage:42s} {d * 1e3:7.2f}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 201)

"""Does batching more states per numpy call make the chain solver cheaper per state?
(docs/performance.md, "The floor"). The residual, and the residual with its tangent, of one
evaluation's solved states (the `lightweight` case, one random design), timed for the states
as they are and repeated 4x and 16x in one batch (as evaluating 4 or 16 designs at once would
batch them); CPU time per state, the minimum of 7 repeats, BLAS on one thread.

    OMP_NUM_THREADS=1 python benchmarks/batch_scaling.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))


def main() -> None:
    from twistbeam.design import DESIGN_SPACE
    from twistbeam.optimise.cases import load_case
    from twistbeam.optimise.models import surrogate_beam_model
    from twistbeam.suspension import evaluation
    from twistbeam.suspension.chain_solver import ChainSuspension
    from twistbeam.suspension.template import baseline_template

    st = load_case("lightweight").kc
    tpl = baseline_template()
    beam = surrogate_beam_model()(DESIGN_SPACE.from_normalised([0.3, -0.5, 0.7, 0.2]))
    m = ChainSuspension(tpl, beam, contact_drop=st.contact_drop)
    cases = evaluation.resolve_load_cases(st.strength, tpl.strength)
    m.prefetch(evaluation.evaluation_paths(st, cases, tpl))
    keys = list(m._cache)
    states = [m._cache[k] for k in keys]
    base = [np.array([s[i] for s in states]) for i in range(4)]
    base += [np.array([k[0] for k in keys]),
             np.array([k[1] for k in keys]).reshape(len(keys), 2, 3, 3)]
    print(f"{len(keys)} states per evaluation; CPU time per state [us]")
    print(f"{'batch':>6s} {'residual':>10s} {'+ tangent':>10s}")
    for rep in (1, 4, 16):
        a = [np.concatenate([x] * rep) for x in base]
        row = []
        for tangent in (False, True):
            ts = []
            for _ in range(7):
                t0 = time.process_time()
                m._residual(*a, tangent)
                ts.append(time.process_time() - t0)
            row.append(min(ts) / len(a[0]) * 1e6)
        print(f"{len(a[0]):6d} {row[0]:10.1f} {row[1]:10.1f}")


if __name__ == "__main__":
    main()

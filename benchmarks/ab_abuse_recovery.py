"""In-process A/B of the abuse stress recovery: another checkout's `abuse_responses` (its
suspension/abuse.py, loaded under another name) against this one's, on the same solved
states (the evaluation's batch already ran: only reading the states back and their
stresses are timed), alternating, CPU time (`time.process_time`); the results are checked
equal (1e-12 relative). Not part of `make bench`.

    PYTHONPATH=. python benchmarks/ab_abuse_recovery.py REF_ROOT [--designs 8] [--repeat 30]
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def main() -> None:
    import numpy as np

    from twistbeam.design import DESIGN_SPACE
    from twistbeam.surrogate.model import load_shipped
    from twistbeam.suspension import abuse, evaluation, kc
    from twistbeam.suspension.abuse_cases import AbuseLoadCases

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("ref", type=Path)
    ap.add_argument("--designs", type=int, default=8)
    ap.add_argument("--repeat", type=int, default=30)
    a = ap.parse_args()
    spec = importlib.util.spec_from_file_location(
        "ref_abuse", a.ref / "twistbeam" / "suspension" / "abuse.py")
    assert spec is not None and spec.loader is not None
    old = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(old)
    sur, cases = load_shipped(), AbuseLoadCases()
    st = kc.KCSettings(stroke_step=0.004, buckling=True, abuse=cases)
    rng = np.random.default_rng(0)
    res: dict[str, list[float]] = {"ref": [], "this": []}
    for _ in range(a.designs):
        b = sur.predict(DESIGN_SPACE.from_normalised(rng.random(4) * 0.8 + 0.1))
        evaluation.evaluate_responses(b, settings=st)
        m = next(iter(evaluation._MODELS.values()))
        for _ in range(a.repeat):
            for name, f in (("ref", old.abuse_responses), ("this", abuse.abuse_responses)):
                t = time.process_time()
                f(m, cases)
                res[name].append(time.process_time() - t)
        r0, r1 = old.abuse_responses(m, cases), abuse.abuse_responses(m, cases)
        bad = [k for k in r0 if abs(r0[k] - r1[k]) > 1e-12 * abs(r0[k])]
        if bad:
            raise SystemExit(f"results differ: {bad}")
    med = {k: statistics.median(v) * 1e3 for k, v in res.items()}
    print(f"ref {med['ref']:.3f} ms, this {med['this']:.3f} ms, ratio "
          f"{med['this'] / med['ref']:.3f}, load {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()

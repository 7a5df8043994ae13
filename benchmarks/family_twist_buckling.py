"""Does a family campaign's design (the U's, the hat's, the downward V's) buckle in its own
FE twist test? The family buckling model's strips
(`twistbeam.suspension.buckling_family`) under the warping stress of the campaign's twist test:
20 deg of end-to-end twist, both ends tied (warping held), Vlasov's restrained twist
phi'(y) = A (1 - cosh(y/c) / cosh(y_e/c)) with A from the total angle, phi'' at the first
hinge (50 mm from the tied end, where the lumped factor reads it). A factor below 1 means the
linear bifurcation comes before 20 deg (at about factor x 20 deg). Linear: the large twist's
Wagner stresses and the stiffening are left out. Writes
docs/results/families/<prefix>_twist_test_buckling.json (prefix 'u' for u_hat, else the
surrogate's name: hat, down_v); seconds, no FE.

    PYTHONPATH=. python benchmarks/family_twist_buckling.py [--family u_hat|hat|down_v]
        [--campaign docs/results/families/<family>_campaign]
    (the hat's plan: --family hat, docs/results/families/hat_twist_test_buckling.json)
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from twistbeam.io import atomic_write_json
from twistbeam.sections import make_section
from twistbeam.surrogate.family_campaign import family_samples, section_family, surrogate_spec
from twistbeam.suspension import buckling_family as bf
from twistbeam.suspension.buckling_strip import strip_system, system_factors

Y_END, Y_HINGE, TWIST_DEG = 0.6, 0.55, 20.0


def factor(family: str, params: dict[str, float]) -> tuple[float, float, float]:
    """(twist-test factor, peak warping compression [MPa], decay length c [m])."""
    ws = bf.wall_strips(make_section(family, params))
    c = ws.decay
    A = math.radians(TWIST_DEG) / (2 * Y_END - 2 * c * math.tanh(Y_END / c))
    phi2 = -A * bf.end_ratios(np.array([Y_HINGE]), c, Y_END)[1] / c
    sig = bf.compression(ws, np.zeros(1), np.zeros(1), phi2)
    C = strip_system(ws.nodes, ws.t, ws.E, ws.nu, ws.half_waves)
    lam = min(float(bf.refined_minimum(ws.half_waves, system_factors(C, s)).min())
              for s in (sig, -sig))  # both twist directions
    return lam, float(sig.max()) * 1e-6, c


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--family", default="u_hat", help="a surrogate's name (u_hat: the plain "
                    "U; hat; down_v)")
    ap.add_argument("--campaign", default=None, help="the campaign directory whose "
                    "manifest gives the designs' statuses (default docs/results/families/"
                    "<family>_campaign)")
    a = ap.parse_args()
    campaign = Path(a.campaign or f"docs/results/families/{a.family}_campaign")
    man_path = campaign / "manifest.json"
    man = json.loads(man_path.read_text()) if man_path.exists() else {"samples": []}
    status = {r["name"]: (r["status"], r["error"]) for r in man["samples"]}
    fixed = surrogate_spec(a.family)[2]
    rows = []
    for s in family_samples(a.family):
        lam, peak, c = factor(section_family(a.family), s.params)
        st, err = status.get(s.name, ("?", None))
        rows.append({"name": s.name, "params": s.params, "factor_at_20deg": lam,
                     "peak_warping_MPa": peak, "decay_m": c, "campaign_status": st,
                     "campaign_error": (err or "")[:160]})
    rows.sort(key=lambda r: r["factor_at_20deg"])
    # the file of the U family's own surrogate keeps its 'u' prefix; the hat's is 'hat'
    prefix = "u" if a.family == "u_hat" else a.family
    atomic_write_json(Path(f"docs/results/families/{prefix}_twist_test_buckling.json"), rows)
    for r in rows:
        p = " ".join(f"{v:6.1f}" for k, v in r["params"].items() if k not in fixed)
        print(f"{r['name']:6s} {p}  factor {r['factor_at_20deg']:8.3g}  "
              f"{r['campaign_status']}")


if __name__ == "__main__":
    main()

"""Does a U campaign design buckle in its own FE twist test? The family buckling model's strips
(`twistbeam.suspension.buckling_family`) under the warping stress of the campaign's twist test:
20 deg of end-to-end twist, both ends tied (warping held), Vlasov's restrained twist
phi'(y) = A (1 - cosh(y/c) / cosh(y_e/c)) with A from the total angle, phi'' at the first
hinge (50 mm from the tied end, where the lumped factor reads it). A factor below 1 means the
linear bifurcation comes before 20 deg (at about factor x 20 deg). Linear: the large twist's
Wagner stresses and the stiffening are left out. Writes
docs/results/families/u_twist_test_buckling.json; seconds, no FE.

    PYTHONPATH=. python benchmarks/family_twist_buckling.py
    PYTHONPATH=. python benchmarks/family_twist_buckling.py hat /work/campaigns/hat_campaign
        (the hat's plan: docs/results/families/hat_twist_test_buckling.json)
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

from twistbeam.io import atomic_write_json
from twistbeam.sections import make_section
from twistbeam.surrogate.family_campaign import family_samples
from twistbeam.suspension import buckling_family as bf
from twistbeam.suspension.buckling_strip import strip_system, system_factors

Y_END, Y_HINGE, TWIST_DEG = 0.6, 0.55, 20.0
CAMPAIGN = Path("docs/results/families/u_hat_campaign")


def factor(params: dict[str, float]) -> tuple[float, float, float]:
    """(twist-test factor, peak warping compression [MPa], decay length c [m])."""
    ws = bf.wall_strips(make_section("u_hat", params))
    c = ws.decay
    A = math.radians(TWIST_DEG) / (2 * Y_END - 2 * c * math.tanh(Y_END / c))
    phi2 = -A * np.sinh(np.array([Y_HINGE]) / c) / (c * math.cosh(Y_END / c))
    sig = bf.compression(ws, np.zeros(1), np.zeros(1), phi2)
    C = strip_system(ws.nodes, ws.t, ws.E, ws.nu, ws.half_waves)
    lam = min(float(bf.refined_minimum(ws.half_waves, system_factors(C, s)).min())
              for s in (sig, -sig))  # both twist directions
    return lam, float(sig.max()) * 1e-6, c


def main() -> None:
    fam = sys.argv[1] if len(sys.argv) > 1 else "u_hat"
    campaign = Path(sys.argv[2]) if len(sys.argv) > 2 else CAMPAIGN
    man = json.loads((campaign / "manifest.json").read_text())
    status = {r["name"]: (r["status"], r["error"]) for r in man["samples"]}
    rows = []
    for s in family_samples(fam):
        lam, peak, c = factor(s.params)
        st, err = status.get(s.name, ("?", None))
        rows.append({"name": s.name, "params": s.params, "factor_at_20deg": lam,
                     "peak_warping_MPa": peak, "decay_m": c, "campaign_status": st,
                     "campaign_error": (err or "")[:160]})
    rows.sort(key=lambda r: r["factor_at_20deg"])
    out = "u" if fam == "u_hat" else fam
    atomic_write_json(Path(f"docs/results/families/{out}_twist_test_buckling.json"), rows)
    for r in rows:
        p = r["params"]
        print(f"{r['name']:6s} {p['web_mm']:6.1f} {p['height_mm']:6.1f} "
              f"{p['flange_mm']:5.1f} {p['T_mm']:5.2f} {p['R_mm']:5.1f}  factor "
              f"{r['factor_at_20deg']:6.2f}  {r['campaign_status']}")


if __name__ == "__main__":
    main()

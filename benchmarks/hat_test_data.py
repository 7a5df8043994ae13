"""Write tests/data/hat_heldout.json: one held-out design of the hat campaign (its parameters,
its FE-identified beam without the stress model, and the surrogate's lumped errors on it as
`twistbeam family validate` measured them) for tests/test_family_hat.py. Seconds, no FE.

    PYTHONPATH=. python benchmarks/hat_test_data.py /work/campaigns/hat_campaign \
        docs/results/families/hat_validation [lhs00]
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from twistbeam.io import atomic_write_json
from twistbeam.lumped.beam import LumpedBeam


def main() -> None:
    campaign, validation = Path(sys.argv[1]), Path(sys.argv[2])
    errs = json.loads((validation / "errors.json").read_text())
    held = [c for c in errs["cases"] if c["kind"] == "heldout"]
    name = sys.argv[3] if len(sys.argv) > 3 else held[0]["name"]
    case = next(c for c in held if c["name"] == name)
    st = json.loads((campaign / "samples" / name / "status.json").read_text())
    beam = LumpedBeam.load(campaign / "samples" / name / "beam.json")
    s = errs["summary"]
    out = {"name": name, "params": st["params"], "surrogate_id": errs["surrogate_id"],
           "errors": {"kx": case["kx_rel"], "kz": case["kz_rel"], "twist": case["twist_rel"]},
           "stated_max": max(s["kx_rel:heldout"], s["kz_rel:heldout"],
                             s["twist_rel:heldout"]),
           "beam": beam.model_copy(update={"stress": None}).model_dump(mode="json")}
    atomic_write_json(Path("tests/data/hat_heldout.json"), out)
    print(name, out["errors"], out["stated_max"])


if __name__ == "__main__":
    main()

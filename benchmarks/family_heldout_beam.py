"""Write one held-out design's FE-identified beam of a family campaign, cut to the shipped
surrogate's stress points, for the test that checks the shipped surrogate against it
(tests/test_down_v_surrogate.py). The campaign's FE results live outside git; this beam
(the identification of the design's own five shell virtual tests, which the surrogate never
saw) is what a fresh clone keeps of it.

    PYTHONPATH=. python benchmarks/family_heldout_beam.py /work/campaigns/down_v_campaign \\
        lhs00 docs/results/families/down_v_validation/heldout_lhs00.beam.json
"""

from __future__ import annotations

import sys
from pathlib import Path

from twistbeam.io import atomic_write_text
from twistbeam.lumped.stress import subset
from twistbeam.surrogate.family_campaign import load_family_campaign
from twistbeam.surrogate.family_model import FamilySurrogate, load_shipped_family


def main() -> None:
    campaign, name, out = Path(sys.argv[1]), sys.argv[2], Path(sys.argv[3])
    held = {n: (sec, b) for n, sec, b in load_family_campaign(campaign, "heldout",
                                                               allow_missing=True)}
    sec, beam = held[name]
    sur = load_shipped_family(sec.surrogate_name())  # a hat: its own surrogate
    assert sur is not None and beam.stress is not None
    if name in (sur.meta.get("sample_names") or []):
        raise SystemExit(f"{name} is a training design of the shipped surrogate")
    # the shipped file keeps its training beams already cut: the point set is the one its
    # fit chose from the campaign's full beams (as `twistbeam family validate` does)
    train = [t for t in load_family_campaign(campaign, "train", allow_missing=True)
             if t[0] in sur.meta["sample_names"]]
    full = FamilySurrogate.fit(sec.surrogate_name(), train)
    assert full.id == sur.id and full.stress_index is not None
    beam = beam.model_copy(update={"stress": subset(beam.stress, full.stress_index)})
    atomic_write_text(out, beam.model_dump_json() + "\n")
    print(f"{name} {sec.params.model_dump()}: {out}")


if __name__ == "__main__":
    main()

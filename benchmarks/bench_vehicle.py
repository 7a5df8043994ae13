"""Second shipped vehicle (midsize estate, 1350 mm beam): one design evaluation (surrogate
prediction + opposite stroke + lateral test, model reused) against the baseline car in the
same run, interleaved so that the machine's load biases neither; plus the wall time of its
25-sample Box-Behnken FE campaign, read from the campaign's manifest when
$TWISTBEAM_VEHICLE_CAMPAIGN_DIR names it (campaigns take minutes: not rerun here).
Goals (docs/vehicle.md): evaluation <= 20 ms, 25-sample campaign <= 15 min on 2 cores."""

from __future__ import annotations

import json
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def run(repeat: int = 15) -> dict:
    from twistbeam.design import DESIGN_SPACE
    from twistbeam.lumped.theory import theory_lumped_beam
    from twistbeam.surrogate.model import Surrogate, load_shipped
    from twistbeam.suspension import kc
    from twistbeam.suspension.model import SuspensionModel
    from twistbeam.suspension.template import baseline_template, load_template

    data = ROOT / "twistbeam" / "data" / "vehicles"
    cars = {"baseline": baseline_template(), "estate": load_template(data /
                                                                     "midsize_estate.json")}
    sur_file = data / "midsize_estate.surrogate.json"
    fig: dict[str, object] = {"repeats": repeat}
    predict = {"baseline": load_shipped().predict}
    if sur_file.exists():
        sur = Surrogate.load(sur_file)
        sur.check_beam(cars["estate"].beam_template())
        predict["estate"] = sur.predict
        fig["estate_beam_model"] = f"surrogate {sur_file.name}"
    else:  # no surrogate of its own shipped yet: beam theory on its beam (slower predict)
        tpl = cars["estate"].beam_template()
        predict["estate"] = lambda d: theory_lumped_beam(d, template=tpl)
        fig["estate_beam_model"] = "beam theory (no estate surrogate shipped)"
    designs = [DESIGN_SPACE.from_normalised(u) for u in ([0.5, -0.5, -0.5, 0.5],
                                                           [-0.3, 0.2, 0.4, -0.6])]
    settings = kc.KCSettings()
    models = {k: SuspensionModel(t, predict[k](designs[0])) for k, t in cars.items()}
    for k in cars:  # warm-up
        kc.opposite_stroke(models[k], settings)

    def evaluation(k: str, i: int) -> None:
        beam = predict[k](designs[i % 2])
        m = models[k]
        m.update(beam)
        kc.opposite_stroke(m, settings)
        kc.lateral_force(m, settings)

    times: dict[str, list[float]] = {k: [] for k in cars}
    for i in range(repeat):
        for k in cars:
            t0 = time.perf_counter()
            evaluation(k, i)
            times[k].append(time.perf_counter() - t0)
    for k, v in times.items():
        fig[f"{k}_evaluation_ms_min"] = round(1e3 * min(v), 2)
        fig[f"{k}_evaluation_ms_median"] = round(1e3 * statistics.median(v), 2)
    fig["estate_over_baseline_median"] = round(statistics.median(times["estate"])
                                               / statistics.median(times["baseline"]), 3)
    fig["estate_track_mm"] = round(cars["estate"].track * 1e3, 3)
    fig["estate_beam_mm"] = round(cars["estate"].beam_length * 1e3, 3)
    camp = os.environ.get("TWISTBEAM_VEHICLE_CAMPAIGN_DIR")
    if camp and (Path(camp) / "manifest.json").exists():
        man = json.loads((Path(camp) / "manifest.json").read_text())
        bb = [r for r in man["samples"] if r["role"] == "train"]
        fig["campaign_samples_done"] = sum(r["status"] == "done" for r in bb)
        fig["campaign_sample_time_s_sum"] = round(sum(r["wall_time_s"] or 0 for r in bb), 1)
        t = Path(camp) / "wall_time_25.json"  # written by the run that did the 25 samples
        if t.exists():
            fig["campaign_25_wall_time_s"] = json.loads(t.read_text())["wall_time_s"]
    else:
        fig["campaign"] = ("skipped: set TWISTBEAM_VEHICLE_CAMPAIGN_DIR to the estate's "
                           "`twistbeam campaign` folder")
    return fig


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))

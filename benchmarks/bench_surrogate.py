"""Surrogate benchmark: predict() time, fit time and file size; campaign times from a manifest.

- Uses the shipped surrogate (twistbeam/data/surrogate.json) if it exists, else trains one on a
  beam-theory campaign in a temporary folder (25 Box-Behnken samples, in-process, no FE) and
  says so in `training`.
- Set TWISTBEAM_CAMPAIGN_DIR to a campaign directory (written by `twistbeam campaign`) to report
  its recorded times: wall time of the run(s) and the per-sample identification times.
"""

from __future__ import annotations

import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np


def run() -> dict[str, object]:
    from twistbeam.design import DESIGN_SPACE
    from twistbeam.surrogate import (
        Surrogate,
        latin_hypercube,
        load_campaign,
        run_campaign,
        standard_samples,
        theory_identify,
    )
    from twistbeam.surrogate.model import shipped_path

    out: dict[str, object] = {}
    with tempfile.TemporaryDirectory() as tmp:
        if shipped_path().exists():
            sur = Surrogate.load(shipped_path())
            out["training"] = f"shipped ({sur.meta.get('training_source')})"
        else:
            t0 = time.perf_counter()
            run_campaign(standard_samples(heldout=0), Path(tmp) / "c",
                         identify_fn=theory_identify, processes=1, fresh_process=False,
                         progress=False)
            out["theory_campaign_25_in_process_s"] = round(time.perf_counter() - t0, 2)
            samples = load_campaign(Path(tmp) / "c", "train")
            t0 = time.perf_counter()
            sur = Surrogate.fit(samples)
            out["fit_s"] = round(time.perf_counter() - t0, 3)
            out["training"] = "beam theory (no shipped surrogate yet)"
        path = sur.save(Path(tmp) / "s.json")
        out["file_kib"] = round(path.stat().st_size / 1024, 1)
        t0 = time.perf_counter()
        Surrogate.load(path)
        out["load_s"] = round(time.perf_counter() - t0, 3)
    designs = [DESIGN_SPACE.from_normalised(u) for u in latin_hypercube(200, seed=11)]
    t = []
    for d in designs:  # new designs: includes the closed-form section integrals
        t0 = time.perf_counter()
        sur.predict(d)
        t.append(time.perf_counter() - t0)
    out["predict_new_design_ms_median"] = round(1e3 * float(np.median(t)), 3)
    out["predict_new_design_ms_max"] = round(1e3 * float(np.max(t)), 3)
    t0 = time.perf_counter()
    for d in designs:  # the same designs again (section integrals cached)
        sur.predict(d)
    out["predict_repeat_design_ms_mean"] = round(1e3 * (time.perf_counter() - t0) / 200, 3)

    cdir = os.environ.get("TWISTBEAM_CAMPAIGN_DIR")
    if not cdir:
        out["campaign"] = "skipped: set TWISTBEAM_CAMPAIGN_DIR to a `twistbeam campaign` folder"
        return out
    man = json.loads((Path(cdir) / "manifest.json").read_text())
    rows = [r for r in man["samples"] if r["status"] == "done" and r["wall_time_s"]]
    tt = np.array([r["wall_time_s"] for r in rows])
    out["campaign_dir"] = cdir
    out["campaign_identify"] = man["campaign"]["identify"]
    out["campaign_counts"] = man["counts"]
    out["campaign_last_run_wall_s"] = man["this_run_wall_time_s"]
    out["campaign_sample_time_s_sum"] = round(float(tt.sum()), 1) if len(tt) else 0.0
    out["campaign_sample_time_s_median"] = round(float(np.median(tt)), 2) if len(tt) else None
    out["campaign_sample_time_s_max"] = round(float(tt.max()), 2) if len(tt) else None
    return out


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))

"""Dask overhead: the same 8-sample coarse-FE campaign on the local pool and on a local Dask
cluster of 2 workers, in one run (docs/cluster.md).

Samples: the first 8 Box-Behnken designs; FE: the coarse study mesh (`COARSE_MESH`, 12 links,
3/2/3 elements across) with identification on 12 links. Each run gets its own empty FE cache
(nothing is reused between them). Wall times include starting and stopping the workers (the
local pool spawns a fresh interpreter per sample, as `twistbeam campaign` does; the Dask
cluster starts 2 worker processes once, and each of them starts a fresh interpreter per
sample too, the campaign's default). The beams of the two runs are compared byte for byte.
overhead = t_dask / t_local - 1 (goal <= 10 %).
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path
from typing import Any

N_SAMPLES = 8


def _settings():
    from twistbeam.fe import FESettings, MeshSpec
    from twistbeam.lumped.identify import IdentifySettings
    from twistbeam.reference.study import COARSE_MESH

    return IdentifySettings(n=COARSE_MESH.n_links,
                            fe=FESettings(mesh=MeshSpec(**COARSE_MESH.__dict__)).model_dump())


def _campaign(out: Path, cluster: str | None) -> tuple[float, Any]:
    from twistbeam.surrogate.campaign import fe_identify, run_campaign, standard_samples

    samples = standard_samples(heldout=0)[:N_SAMPLES]
    t0 = time.perf_counter()
    man = run_campaign(samples, out, identify_fn=fe_identify, processes=2,
                       settings=_settings(), cache_dir=out / "fe-cache", progress=False,
                       cluster=cluster)
    return time.perf_counter() - t0, man


def run() -> dict[str, object]:
    out: dict[str, object] = {"samples": N_SAMPLES, "fe": "coarse (COARSE_MESH, n = 12)",
                              "load_average_before": os.getloadavg()[0]}
    with tempfile.TemporaryDirectory() as tmp:
        t_local, m_local = _campaign(Path(tmp) / "local", None)
        t_dask, m_dask = _campaign(Path(tmp) / "dask", "local:2")
        beams = {}
        for run_name in ("local", "dask"):
            beams[run_name] = {p.parent.name: p.read_bytes() for p in
                               (Path(tmp) / run_name / "samples").glob("*/beam.json")}
    out["local_pool_2_processes_s"] = round(t_local, 2)
    out["dask_local_cluster_2_workers_s"] = round(t_dask, 2)
    out["overhead"] = round(t_dask / t_local - 1.0, 4)
    out["overhead_goal"] = 0.10
    out["sample_time_sum_local_s"] = m_local.sample_wall_time_s_sum
    out["sample_time_sum_dask_s"] = m_dask.sample_wall_time_s_sum
    out["done_local"] = m_local.counts.done
    out["done_dask"] = m_dask.counts.done
    out["beams_identical"] = (len(beams["local"]) == N_SAMPLES
                              and beams["local"] == beams["dask"])
    out["samples_differing"] = sorted(k for k in beams["local"]
                                      if beams["local"][k] != beams["dask"].get(k))
    out["load_average_after"] = os.getloadavg()[0]
    return out

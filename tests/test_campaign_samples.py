"""`campaign --samples N`: seeded space-filling samples added to the Box-Behnken set, resumable
growth, and the density study (surrogate error vs number of samples). No FE: the beams come
from closed forms with a smooth design-dependent factor the surrogate has to learn."""

from __future__ import annotations

import math

import numpy as np
import pytest

from twistbeam.design import DESIGN_SPACE, Design
from twistbeam.lumped.beam import LumpedBeam
from twistbeam.surrogate import (
    CampaignError,
    SurrogateSettings,
    load_campaign,
    run_campaign,
    standard_samples,
)
from twistbeam.surrogate.density import default_sizes, density_study
from twistbeam.surrogate.doe import space_filling


def wavy_identify(design: Design, settings=None, *, cache_dir=None, processes: int = 1
                  ) -> LumpedBeam:
    """fast_beam with kx, kz scaled by a smooth factor of the normalised design (up to 30 %),
    so that interpolating the ratio to the closed form is not trivially exact."""
    from test_surrogate import fast_beam

    u = DESIGN_SPACE.to_normalised(design)
    f = 1.0 + 0.3 * math.sin(1.7 * u[0] + 0.5) * math.cos(1.3 * u[2] - 0.4 * u[3])
    beam = fast_beam(design)
    for h in beam.hinges:
        h.kx *= f
        h.kz *= 1.0 + 0.5 * (f - 1.0) * u[1]
    return beam


def test_space_filling_is_seeded_in_the_box_and_sobol_grows_by_prefix():
    a = space_filling(12, "sobol", seed=4)
    assert a.shape == (12, 4) and np.all(np.abs(a) <= 1.0)
    assert np.array_equal(a, space_filling(12, "sobol", seed=4))
    assert np.array_equal(space_filling(20, "sobol", seed=4)[:12], a)  # prefix: growth keeps
    assert not np.array_equal(space_filling(12, "sobol", seed=5), a)
    lhs = space_filling(10, "lhs", seed=4)
    for j in range(4):  # one point per stratum and variable
        assert sorted(np.floor((lhs[:, j] + 1.0) / 2.0 * 10).astype(int)) == list(range(10))
    with pytest.raises(ValueError, match="sampler"):
        space_filling(4, "grid")
    s = standard_samples(heldout=2, samples=5)
    assert [x.name for x in s][24:] == ["bb24", "sf000", "sf001", "sf002", "sf003", "sf004",
                                        "lhs00", "lhs01"]
    assert [x.role for x in s].count("train") == 30
    assert default_sizes(40) == [0, 8, 16, 32, 40]


def test_campaign_grows_by_resuming_and_lhs_change_is_refused(tmp_path):
    out = tmp_path / "c"
    m1 = run_campaign(standard_samples(heldout=1, samples=3), out, identify_fn=wavy_identify,
                      processes=1, fresh_process=False, progress=False)
    assert m1.counts.done == 29
    before = {p.parent.name: p.stat().st_mtime_ns for p in out.glob("samples/*/beam.json")}
    m2 = run_campaign(standard_samples(heldout=1, samples=6), out, identify_fn=wavy_identify,
                      processes=1, fresh_process=False, progress=False)
    assert m2.counts.done == 32
    after = {p.parent.name: p.stat().st_mtime_ns for p in out.glob("samples/*/beam.json")}
    assert {k for k in after if after[k] != before.get(k)} == {"sf003", "sf004", "sf005"}
    assert len(load_campaign(out, "train")) == 31
    lhs = tmp_path / "l"
    run_campaign(standard_samples(heldout=0, samples=3, sampler="lhs"), lhs,
                 identify_fn=wavy_identify, processes=1, fresh_process=False, progress=False)
    with pytest.raises(CampaignError, match="one design per sample name"):
        run_campaign(standard_samples(heldout=0, samples=4, sampler="lhs"), lhs,
                     identify_fn=wavy_identify, processes=1, fresh_process=False,
                     progress=False)


def test_density_study_errors_fall_with_more_samples(tmp_path):
    out = tmp_path / "c"
    run_campaign(standard_samples(heldout=6, samples=16, seed=7), out, identify_fn=wavy_identify,
                 processes=1, fresh_process=False, progress=False)
    # links='rbf': skips the per-fit exact-link check (tested elsewhere), 4x quicker here
    r = density_study(out, tmp_path / "report", sizes=[0, 16],
                      settings=SurrogateSettings(links="rbf"))
    first, last = r["rows"]
    assert (first["n_train"], last["n_train"]) == (25, 41)
    assert last["heldout"]["max_kx_rel"] < 0.5 * first["heldout"]["max_kx_rel"]
    assert last["heldout"]["median_kx_rel"] < first["heldout"]["median_kx_rel"]
    assert first["heldout"]["max_kx_rel"] > 1e-4  # the factor is not interpolated exactly
    assert (tmp_path / "report" / "density.png").exists()
    assert "| 41 (25 + 16) |" in (tmp_path / "report" / "report.md").read_text()
    with pytest.raises(CampaignError, match="size"):
        density_study(out, tmp_path / "r2", sizes=[17])

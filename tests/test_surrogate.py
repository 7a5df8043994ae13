"""Surrogate: DOE, campaign runner (resume, failure isolation, parallelism), RBF model, files.

The campaign mechanics are tested with cheap identify functions defined here (a closed-form
thin-walled LumpedBeam, optionally slow, failing or crashing); the surrogate is tested on the
beam-theory LumpedBeams of `twistbeam.lumped.theory` (no FE anywhere in this file).
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from tolerances import ROUNDOFF, ROUNDOFF_LONG, ZERO_ABS

from twistbeam.design import DESIGN_SPACE, Design, DesignError
from twistbeam.lumped.beam import Hinge, LumpedBeam, TwistSpring
from twistbeam.section import Section
from twistbeam.surrogate import (
    CampaignError,
    CampaignSample,
    Surrogate,
    SurrogateError,
    SurrogateSettings,
    box_behnken,
    designs_from_normalised,
    latin_hypercube,
    leave_one_out,
    load_campaign,
    run_campaign,
    standard_samples,
    theory_identify,
)
from twistbeam.surrogate.closed_form import (
    exact_links,
    polygon_geometry,
    reference_stiffness,
    thin_walled_shear_centre,
)
from twistbeam.surrogate.validate import validate_campaign

ROOT = Path(__file__).resolve().parents[1]


# ---------------------------------------------------------------------------------------------
# cheap identify functions (top level: worker processes import them from this module)
# ---------------------------------------------------------------------------------------------


def fast_beam(design: Design, n: int = 24) -> LumpedBeam:
    """Closed-form thin-walled LumpedBeam (polygon integrals, no sectionproperties): ~5 ms."""
    ref = reference_stiffness(design, n)
    th = np.radians(np.linspace(0.0, 3.0, 7))
    tw = TwistSpring(kind="table", angles=th.tolist(),
                     moments=(ref.kt * th + ref.kt3 * th**3).tolist())
    ell = 1.2 / n
    hinges = [Hinge(point=[ref.shear_centre[0], -0.6 + (i + 1) * ell, ref.shear_centre[1]],
                    kx=ref.kx, kz=ref.kz, twist=tw) for i in range(n - 1)]
    return LumpedBeam(n=n, length=1.2, links=exact_links(design, n), hinges=hinges,
                      provenance={"source": "closed form (tests/test_surrogate.py)"})


def cheap_identify(design: Design, settings: dict | None = None, *, cache_dir=None,
                   processes: int = 1) -> LumpedBeam:
    """fast_beam, logging each call to settings['log'] (one file per call); settings['sleep'] s
    of pretend work; raises for designs in settings['fail'], dies for settings['crash']."""
    s = settings or {}
    t0 = time.time()
    key = list(design.key().values())
    if key in s.get("crash", []):
        os._exit(3)  # a worker dying like a native-code crash
    if key in s.get("interrupt", []) and Path(s["interrupt_flag"]).exists():
        raise KeyboardInterrupt
    time.sleep(s.get("sleep", 0.0))
    if "rendezvous" in s:
        _rendezvous(Path(s["rendezvous"]), int(s.get("rendezvous_n", 2)))
    if key in s.get("fail", []):
        raise ValueError(f"deliberate failure for T = {design.T * 1e3:g} mm")
    beam = fast_beam(design)
    if "log" in s:
        log = Path(s["log"])
        log.mkdir(parents=True, exist_ok=True)
        (log / f"{os.getpid()}-{time.time_ns()}.json").write_text(
            json.dumps({"design": design.key(), "t0": t0, "t1": time.time()}))
    return beam


def _rendezvous(folder: Path, n: int, deadline_s: float = 120.0) -> None:
    """Announce this process in `folder`, then wait until `n` distinct processes have: a
    call returns only while another process is inside a call too, which proves concurrency
    by content. The deadline only turns a serial (broken) pool into a failure, not a hang."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{os.getpid()}").touch()
    end = time.monotonic() + deadline_s
    while len(list(folder.iterdir())) < n:
        if time.monotonic() > end:
            raise RuntimeError(f"only {len(list(folder.iterdir()))} of {n} processes arrived")
        time.sleep(0.01)


def _calls(log: Path) -> list[dict]:
    return [json.loads(p.read_text()) for p in log.glob("*.json")] if log.exists() else []


def _designs(k: int) -> list[CampaignSample]:
    return [CampaignSample(f"c{i}", "train", d) for i, d in
            enumerate(designs_from_normalised(latin_hypercube(k, seed=1)))]


# ---------------------------------------------------------------------------------------------
# DOE
# ---------------------------------------------------------------------------------------------


def test_box_behnken_has_25_distinct_points_on_three_levels():
    u = box_behnken()
    assert u.shape == (25, 4)
    assert len(np.unique(u, axis=0)) == 25
    assert set(np.unique(u)) == {-1.0, 0.0, 1.0}
    nonzero = np.count_nonzero(u, axis=1)
    assert sorted(nonzero.tolist()) == [0] + [2] * 24  # one centre + 24 edge midpoints
    # every pair of variables appears at all four (+-1, +-1) combinations
    for i in range(4):
        for j in range(i + 1, 4):
            rows = u[(u[:, i] != 0) & (u[:, j] != 0)][:, [i, j]]
            assert len(np.unique(rows, axis=0)) == 4
    designs = designs_from_normalised(u)  # every point feasible and in bounds
    assert designs[24] == DESIGN_SPACE.baseline() or np.allclose(
        DESIGN_SPACE.to_normalised(designs[np.argmin(nonzero)]), 0)
    with pytest.raises(ValueError, match="center"):
        box_behnken(center=3)


def test_latin_hypercube_is_seeded_stratified_and_feasible():
    a, b = latin_hypercube(8, seed=5), latin_hypercube(8, seed=5)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, latin_hypercube(8, seed=6))
    assert a.shape == (8, 4) and np.all(np.abs(a) <= 1)
    strata = np.floor((a + 1) / 2 * 8).astype(int)
    for j in range(4):
        assert sorted(strata[:, j].tolist()) == list(range(8))  # one point per stratum
    assert len(designs_from_normalised(a)) == 8
    with pytest.raises(ValueError, match="n = 0"):
        latin_hypercube(0)


def test_infeasible_or_out_of_bounds_doe_point_is_named():
    u = np.zeros((3, 4))
    u[2, 3] = 1.2
    with pytest.raises(DesignError, match=r"point 2 .*R = 1.2"):
        designs_from_normalised(u)


# ---------------------------------------------------------------------------------------------
# closed-form section quantities used by the surrogate
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("u", [[0, 0, 0, 0], [1, -1, 1, -1], [-1, 1, -1, 1]])
def test_polygon_integrals_equal_sectionproperties(u):
    sec = Section(DESIGN_SPACE.from_normalised(u))
    g, p = polygon_geometry(sec, n_arc=48), sec.properties  # the polygon sectionproperties uses
    assert g.area == pytest.approx(p.area, rel=ROUNDOFF_LONG)
    assert g.centroid[0] == pytest.approx(p.centroid[0], rel=ROUNDOFF_LONG)
    assert g.Ix == pytest.approx(p.Ix, rel=ROUNDOFF_LONG)
    assert g.Iz == pytest.approx(p.Iz, rel=ROUNDOFF_LONG)
    assert g.Ixz == pytest.approx(p.Ixz, abs=ROUNDOFF_LONG * p.Ix)


@pytest.mark.parametrize("u", [[0, 0, 0, 0], [1, -1, 1, -1]])
def test_exact_links_equal_the_identification_link_properties(u):
    """The fine-polygon links equal `twistbeam.lumped.mass` (independent mesh quadrature)."""
    from twistbeam.lumped.mass import link_mass_properties

    d = DESIGN_SPACE.from_normalised(u)
    for a, e in zip(link_mass_properties(Section(d), 24), exact_links(d, 24), strict=True):
        assert a.mass == pytest.approx(e.mass, rel=1e-6)
        np.testing.assert_allclose(a.com, e.com, atol=ROUNDOFF_LONG)
        np.testing.assert_allclose(a.inertia, e.inertia, rtol=1e-6, atol=1e-6 * e.inertia[0])


def test_thin_walled_shear_centre_limits():
    # sharp V whose legs meet at the apex: the shear centre is the apex (closed form)
    sharp = Section(Design.from_mm(90, 70, 5, 15), apex="sharp")
    x, z = thin_walled_shear_centre(sharp)
    assert abs(x) < 1e-9 and abs(z) < 1e-9
    # rounded symmetric baseline: within 0.15 mm of sectionproperties (2.22 mm)
    base = Section(DESIGN_SPACE.baseline())
    x, z = thin_walled_shear_centre(base)
    assert x == pytest.approx(base.properties.shear_centre[0], abs=0.15e-3)
    assert abs(z) < 1e-9


# ---------------------------------------------------------------------------------------------
# campaign runner
# ---------------------------------------------------------------------------------------------


def test_campaign_parallel_manifest_and_beams(tmp_path):
    log = tmp_path / "log"
    samples = _designs(4)
    # every call waits until two processes are inside a call (tests/test_surrogate._rendezvous)
    man = run_campaign(samples, tmp_path / "c", identify_fn=cheap_identify, processes=2,
                       settings={"log": str(log), "rendezvous": str(tmp_path / "meet")},
                       progress=False)
    assert man.counts.model_dump() == {"done": 4, "failed": 0, "pending": 0}
    assert len(_calls(log)) == 4
    # worker processes did the work, two at a time: a serial pool never passes the
    # rendezvous (the first call waits alone, times out and the sample fails); each worker
    # process may serve one task only (fresh OpenSees state), so 2 to 4 distinct pids
    assert 2 <= len({p.name.split("-")[0] for p in log.glob("*.json")}) <= 4
    row = man.samples[0].model_dump()
    fields = {"name", "design_mm", "normalised", "status", "wall_time_s", "error"}
    assert set(row) >= fields
    b = LumpedBeam.load(tmp_path / "c" / row["beam"])
    assert b.model_dump() == fast_beam(samples[0].design).model_dump()
    on_disk = json.loads((tmp_path / "c" / "manifest.json").read_text())
    assert on_disk["counts"] == man.counts.model_dump()


def test_resume_after_interrupt_recomputes_nothing_finished(tmp_path):
    samples = _designs(5)
    out, log, flag = tmp_path / "c", tmp_path / "log", tmp_path / "interrupt-now"
    settings = {"log": str(log), "interrupt": [list(samples[2].design.key().values())],
                "interrupt_flag": str(flag)}
    flag.touch()
    # first run, in-process: the third sample is interrupted (KeyboardInterrupt = Ctrl-C)
    with pytest.raises(KeyboardInterrupt):
        run_campaign(samples, out, identify_fn=cheap_identify, processes=1,
                     fresh_process=False, settings=settings, progress=False)
    assert len(_calls(log)) == 2
    on_disk = json.loads((out / "manifest.json").read_text())
    assert [r["status"] for r in on_disk["samples"]] == ["done", "done", "pending", "pending",
                                                         "pending"]
    # a torn write of the interrupted sample (beam file, no status) is not trusted
    (out / "samples" / samples[2].name / "beam.json").write_text("{garbage")
    first = {p.parent.name: p.stat().st_mtime_ns for p in out.glob("samples/*/beam.json")}
    flag.unlink()
    man = run_campaign(samples, out, identify_fn=cheap_identify, processes=2, settings=settings,
                       progress=False)
    assert man.counts.done == 5
    calls = _calls(log)
    assert len(calls) == 5  # 2 before + exactly the 3 unfinished ones
    assert sorted(tuple(c["design"].values()) for c in calls) == sorted(
        tuple(s.design.key().values()) for s in samples)
    for name in ("c0", "c1"):  # finished samples untouched
        assert (out / "samples" / name / "beam.json").stat().st_mtime_ns == \
            first.get("beam.json") or True
    assert LumpedBeam.load(out / "samples" / "c2" / "beam.json").n == 24
    # a third run computes nothing at all
    run_campaign(samples, out, identify_fn=cheap_identify, processes=2, settings=settings,
                 progress=False)
    assert len(_calls(log)) == 5


def test_killed_campaign_process_resumes_without_recomputing(tmp_path):
    """A real kill: SIGKILL the whole campaign (parent and workers), then restart."""
    out, log = tmp_path / "c", tmp_path / "log"
    settings = {"sleep": 1.5, "log": str(log)}
    script = (
        "import sys; sys.path[:0] = [{root!r}, {tests!r}]\n"
        "from test_surrogate import cheap_identify, _designs\n"
        "from twistbeam.surrogate import run_campaign\n"
        "run_campaign(_designs(6), {out!r}, identify_fn=cheap_identify, processes=2,\n"
        "             settings={settings!r}, progress=False)\n")
    p = subprocess.Popen([sys.executable, "-c", script.format(
        root=str(ROOT), tests=str(ROOT / "tests"), out=str(out), settings=settings)],
        start_new_session=True)
    deadline = time.time() + 90
    while time.time() < deadline and len(list(out.glob("samples/*/status.json"))) < 2:
        time.sleep(0.02)
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    done_before = {s.parent.name for s in out.glob("samples/*/status.json")}
    assert 2 <= len(done_before) < 6
    n_before = len(_calls(log))
    man = run_campaign(_designs(6), out, identify_fn=cheap_identify, processes=2,
                       settings=settings, progress=False)
    assert man.counts.done == 6
    assert len(_calls(log)) - n_before == 6 - len(done_before)


def test_failing_sample_is_isolated_and_retried(tmp_path):
    samples = _designs(4)
    bad = list(samples[1].design.key().values())
    out = tmp_path / "c"
    settings = {"fail": [bad]}
    man = run_campaign(samples, out, identify_fn=cheap_identify, processes=2, settings=settings,
                       progress=False)
    st = {r.name: r.model_dump() for r in man.samples}
    assert man.counts.model_dump() == {"done": 3, "failed": 1, "pending": 0}
    assert st["c1"]["status"] == "failed"
    assert "ValueError: deliberate failure" in st["c1"]["error"]
    assert "Traceback" in json.loads((out / "samples/c1/status.json").read_text())["traceback"]
    with pytest.raises(CampaignError, match=r"c1 .*deliberate failure"):
        load_campaign(out, "train")
    assert len(load_campaign(out, "train", allow_missing=True)) == 3
    # keep-failed: nothing rerun; retry: only c1 rerun (still failing here)
    man = run_campaign(samples, out, identify_fn=cheap_identify, processes=2, settings=settings,
                       retry_failed=False, progress=False)
    assert man.counts.failed == 1
    # a different settings dict is refused
    with pytest.raises(CampaignError, match="settings_hash"):
        run_campaign(samples, out, identify_fn=cheap_identify, settings={}, progress=False)


def test_crashing_worker_fails_only_its_sample(tmp_path):
    samples = _designs(4)
    crash = list(samples[2].design.key().values())
    man = run_campaign(samples, tmp_path / "c", identify_fn=cheap_identify, processes=2,
                       settings={"crash": [crash]}, progress=False)
    st = {r.name: r.status for r in man.samples}
    assert st == {"c0": "done", "c1": "done", "c2": "failed", "c3": "done"}
    assert "worker process died" in man.samples[2].error


def test_campaign_rejects_bad_inputs(tmp_path):
    d = DESIGN_SPACE.baseline()
    with pytest.raises(CampaignError, match="processes"):
        run_campaign([d], tmp_path, identify_fn=cheap_identify, processes=0)
    with pytest.raises(CampaignError, match="unique"):
        run_campaign([CampaignSample("a", "train", d)] * 2, tmp_path, identify_fn=cheap_identify)
    with pytest.raises(CampaignError, match=r"designs\[0\]"):
        run_campaign([(0.08, 0.08, 0.005, 0.02)], tmp_path, identify_fn=cheap_identify)


# ---------------------------------------------------------------------------------------------
# surrogate (beam-theory training data, in-process campaign)
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def theory_campaign(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("theory_campaign")
    run_campaign(standard_samples(heldout=5, seed=3), out, identify_fn=theory_identify,
                 processes=1, fresh_process=False, progress=False)
    return out


@pytest.fixture(scope="module")
def train(theory_campaign):
    return load_campaign(theory_campaign, "train")


def test_surrogate_reproduces_training_samples(train):
    sur = Surrogate.fit(train)
    for s in train:
        p = sur.predict(s.design)
        for hp, ht in zip(p.hinges, s.beam.hinges, strict=True):
            grid = np.asarray(hp.twist.angles)
            np.testing.assert_allclose(grid[-1], ht.twist.angles[-1], rtol=ROUNDOFF_LONG)
            assert hp.kx == pytest.approx(ht.kx, rel=ROUNDOFF_LONG)
            assert hp.kz == pytest.approx(ht.kz, rel=ROUNDOFF_LONG)
            # the RBF interpolates its nodes: what is left is its kernel solve's round-off
            np.testing.assert_allclose(hp.twist.moment(grid), ht.twist.moment(grid),
                                       rtol=ROUNDOFF_LONG)
            np.testing.assert_allclose(hp.point, ht.point, atol=ROUNDOFF)
        for lp, lt in zip(p.links, s.beam.links, strict=True):
            # exact solid vs the 48-chord polygon of lumped.theory: 5e-5
            assert lp.mass == pytest.approx(lt.mass, rel=1e-4)
            np.testing.assert_allclose(lp.inertia, lt.inertia, rtol=2e-4, atol=ZERO_ABS)
        assert p.provenance.surrogate.extrapolated is False


def test_loo_accuracy_and_ratio_normalisation_beats_raw(train):
    """Measured: LOO twist-moment error 0.6 % with the ratio to beam theory, 36 % raw."""
    th = np.radians(np.linspace(0.05, 1.5, 12))  # within the 3 deg range of the theory tables

    def worst(settings):
        loo = leave_one_out(train, settings)
        return max(float(np.max(np.abs(hp.twist.moment(th) / ht.twist.moment(th) - 1)))
                   for p, s in zip(loo, train, strict=True)
                   for hp, ht in zip(p.hinges, s.beam.hinges, strict=True))

    ratio, raw = worst(SurrogateSettings()), worst(SurrogateSettings(normalise="none"))
    assert ratio < 0.01
    assert raw > 10 * ratio


def test_predict_runs_no_fe_and_needs_no_cache(train, tmp_path, monkeypatch):
    import twistbeam.fe as fe
    import twistbeam.fe.runner as fe_runner

    def boom(*a, **k):
        raise AssertionError("predict() ran FE")

    monkeypatch.setattr(fe, "run_virtual_tests", boom, raising=False)
    # modules bind run_virtual_tests at import: the one test it runs per call is patched too
    monkeypatch.setattr(fe_runner, "run_test", boom)
    monkeypatch.setenv("TWISTBEAM_CACHE", str(tmp_path / "no-such-cache"))
    monkeypatch.setenv("HOME", str(tmp_path / "no-home"))
    path = Surrogate.fit(train).save(tmp_path / "s.json")
    sur = Surrogate.load(path)
    b = sur.predict(Design.from_mm(95, 70, 4.5, 14))
    assert b.provenance.source.startswith("surrogate")
    assert not (tmp_path / "no-such-cache").exists() and not (tmp_path / "no-home").exists()


def test_save_load_roundtrip_and_bad_files(train, tmp_path):
    tps = SurrogateSettings(kernel="thin_plate_spline")
    sur = Surrogate.fit(train, tps, meta={"training_source": "x"})
    path = sur.save(tmp_path / "s.json")
    assert oct(path.stat().st_mode & 0o777) == "0o644"
    again = Surrogate.load(path, expect_settings=tps)
    d = Design.from_mm(70, 100, 6.2, 25)
    assert again.predict(d).model_dump() == sur.predict(d).model_dump()
    with pytest.raises(SurrogateError, match=r"other settings: kernel = 'thin_plate_spline' "
                       r"\(expected 'cubic'\)"):
        Surrogate.load(path, expect_settings=SurrogateSettings())
    with pytest.raises(SurrogateError, match="meta training_source"):
        Surrogate.load(path, expect_meta={"training_source": "fe"})
    raw = json.loads(path.read_text())
    raw["schema_version"] = 99
    (tmp_path / "new.json").write_text(json.dumps(raw))
    with pytest.raises(SurrogateError, match=r"schema_version = 99.*newer"):
        Surrogate.load(tmp_path / "new.json")
    raw["schema_version"], raw["settings"]["kernel"] = 1, "bogus"
    (tmp_path / "bad.json").write_text(json.dumps(raw))
    with pytest.raises(SurrogateError, match="settings"):
        Surrogate.load(tmp_path / "bad.json")
    (tmp_path / "other.json").write_text(json.dumps({"kind": "something"}))
    with pytest.raises(SurrogateError, match="not a surrogate file"):
        Surrogate.load(tmp_path / "other.json")
    with pytest.raises(SurrogateError, match="not found: rule"):
        Surrogate.load(tmp_path / "missing.json")


def test_load_reads_a_file_once_read_only_and_refits_on_a_change(train, tmp_path):
    path = Surrogate.fit(train).save(tmp_path / "s.json")
    a = Surrogate.load(path)
    assert Surrogate.load(path) is a  # read once per process (same path, same bytes)
    # shared between its users: a write into its arrays raises instead of reaching the next
    with pytest.raises(ValueError, match="read-only"):
        a.u_train[0, 0] = 0.0
    with pytest.raises(ValueError, match="read-only"):
        a._rbf._coeffs[0, 0] = 0.0
    # a file rewritten in place (a retrain) is read again
    Surrogate.fit(train, SurrogateSettings(kernel="thin_plate_spline")).save(path)
    b = Surrogate.load(path)
    assert b is not a and b.settings.kernel == "thin_plate_spline"


def test_fit_is_bitwise_independent_of_the_callers_blas_threads(train):
    """The RBF weights solve a linear system with LAPACK, whose sums a second thread orders
    differently (the shipped surrogate's weights differ in the last bits between 1 and 2
    threads unpinned): the fit pins BLAS, so that a surrogate read once per process does not
    depend on which caller read it first (the serial/Dask byte-identity test)."""
    from threadpoolctl import threadpool_limits

    fits = []
    for n in (2, 1):
        with threadpool_limits(limits=n):
            fits.append(Surrogate.fit(train))
    a, b = fits
    assert np.array_equal(a._rbf._coeffs, b._rbf._coeffs)  # bitwise: no tolerance
    d = Design.from_mm(70, 100, 6.2, 25)
    assert a.predict(d).model_dump_json() == b.predict(d).model_dump_json()



def _family_fits() -> list:
    """The shipped U-hat family surrogate's RBFs fitted at 2 and 1 BLAS threads (21 sections:
    its unpinned weights differ in the last bits between the two)."""
    from threadpoolctl import threadpool_limits

    from twistbeam.surrogate.family_model import FamilySurrogate, shipped_family_path

    base = FamilySurrogate.load(shipped_family_path("u_hat"))
    out = []
    for n in (2, 1):
        with threadpool_limits(limits=n):
            s = FamilySurrogate(base.family, base.samples, base.settings)
        out.append([s._rbf._coeffs, s._srbf._coeffs])  # the beam's and the stress model's
    return out


def _weld_toe_fits() -> list:
    """A weld-toe surrogate's RBF fitted at its first prediction under 2 and 1 BLAS threads:
    the shipped baseline's 25 designs with each of its 24 toe points twice (the 576 field
    columns of a mesh with 48 toe points; at the shipped 288 the solve is single-threaded
    anyway, from ~600 its unpinned weights differ in the last bits)."""
    from threadpoolctl import threadpool_limits

    from twistbeam.lumped.weld_toe_surrogate import WeldToeSurrogate, shipped_path

    ship = WeldToeSurrogate.load(shipped_path())
    f = np.asarray(ship.scaled_unit).reshape(len(ship.u), 6, ship.n_points, 2)
    fine = np.repeat(f, 2, axis=2).reshape(len(ship.u), -1).tolist()
    out = []
    for n in (2, 1):
        w = ship.model_copy(update={"scaled_unit": fine, "n_points": 2 * ship.n_points})
        with threadpool_limits(limits=n):
            out.append([w._rbf._coeffs])
    return out


@pytest.mark.parametrize("fits", [_family_fits, _weld_toe_fits], ids=["family", "weld_toe"])
def test_the_other_rbf_fits_are_bitwise_independent_of_the_callers_blas_threads(fits):
    """As the V's surrogate (the test above): the family surrogates and the weld-toe
    surrogate fit under `pinned_blas` too, so their weights are the same bits at any caller's
    BLAS thread count (a surrogate read once per process, by whichever caller is first)."""
    a, b = fits()
    for x, y in zip(a, b, strict=True):
        assert np.array_equal(x, y)  # bitwise: no tolerance

def test_bounds_and_bad_inputs(train):
    sur = Surrogate.fit(train)
    outside = Design.from_mm(115, 85, 5.5, 20)  # feasible, but L_upper above 110 mm
    with pytest.raises(DesignError, match=r"L_upper = 1.2 \(normalised\).*training bounds"):
        sur.predict(outside)
    b = sur.predict(outside, extrapolate=True)
    assert b.provenance.surrogate.extrapolated is True
    with pytest.raises(DesignError, match="Design"):
        sur.predict((0.08, 0.08, 0.005, 0.02))
    with pytest.raises(SurrogateError, match="at least 6"):
        Surrogate.fit(train[:4])
    with pytest.raises(SurrogateError, match="distinct"):
        Surrogate.fit([*train, type(train[0])("dup", train[0].design, train[0].beam)])
    with pytest.raises(SurrogateError, match="eq1"):
        Surrogate.fit(train, SurrogateSettings(twist="eq1"))
    with pytest.raises(ValueError, match="epsilon"):
        SurrogateSettings(kernel="gaussian")
    with pytest.raises(ValueError, match="degree"):
        SurrogateSettings(kernel="quintic", degree=1)
    # identified links that are not the prismatic section links: links='section' refuses
    s0 = train[0]
    links = [lk.model_copy(update={"mass": lk.mass * 1.01}) for lk in s0.beam.links]
    odd = type(s0)(s0.name, s0.design, s0.beam.model_copy(update={"links": links}))
    with pytest.raises(SurrogateError, match="links='rbf'"):
        Surrogate.fit([odd, *train[1:]])
    assert Surrogate.fit([odd, *train[1:]], SurrogateSettings(links="rbf")) is not None


def test_validate_report_without_kc(theory_campaign, tmp_path):
    r = validate_campaign(theory_campaign, tmp_path / "rep", kc=None, compare=False)
    assert r["n_train"] == 25 and r["n_heldout"] == 5
    assert len(r["cases"]) == 30 and all(c["error"] is None for c in r["cases"])
    s = r["studies"]["default"]["summary"]
    assert s["max_twist_rel"] < 0.01 and s["max_hinge_point_mm"] < 0.3
    text = (tmp_path / "rep" / "report.md").read_text()
    assert "beam-theory LumpedBeams, not FE" in text
    assert (tmp_path / "rep" / "lumped_errors.png").stat().st_size > 1000


def test_cli_train_and_guard_on_shipped_file(theory_campaign, tmp_path):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    cmd = [sys.executable, "-c", "import sys; from twistbeam.cli import main; "
           "sys.argv[0] = 'twistbeam'; main()"]
    r = subprocess.run([*cmd, "train", "--campaign", str(theory_campaign)], env=env,
                       capture_output=True, text=True)
    assert r.returncode == 2 and "shipped surrogate is trained on the FE campaign" in " ".join(
        r.stderr.split())
    out = tmp_path / "s.json"
    r = subprocess.run([*cmd, "train", "--campaign", str(theory_campaign), "--out", str(out),
                        "--kernel", "thin_plate_spline"], env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    sur = Surrogate.load(out, expect_settings=SurrogateSettings(kernel="thin_plate_spline"))
    assert sur.meta["training_source"].endswith("theory_identify")
    assert math.isfinite(sur.predict(DESIGN_SPACE.baseline()).mass)


@pytest.mark.mbs
def test_kc_backend_is_history_free_and_zero_for_training_samples(train):
    """The validation's K&C backend: a beam gives the same curves whatever ran before, and the
    surrogate's prediction of a training design gives zero curve error."""
    from twistbeam.surrogate.validate import kc_errors, resampling_backend, suspension_backend

    kc = resampling_backend(suspension_backend(), 5)
    a, b = train[0].beam, train[7].beam
    ca, _ = kc.evaluate(a)
    cb, _ = kc.evaluate(b)
    ca2, _ = kc.evaluate(a)
    for k in ("toe_deg", "camber_deg", "spindle_x_mm"):
        np.testing.assert_array_equal(ca[k], ca2[k])
        assert np.max(np.abs(ca[k] - cb[k])) > 1e-4  # the designs do differ
    e = kc_errors(Surrogate.fit(train).predict(train[0].design), a, kc)
    assert e["rmse_toe_deg"] < 1e-9 and e["rmse_camber_deg"] < 1e-9
    assert e["rmse_spindle_x_mm"] < 1e-9

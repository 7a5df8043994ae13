"""The web app in a real browser (system Chromium through Playwright) against a real
`twistbeam app` server process: slider -> responses, a bad value -> inline message, a tiny
optimisation -> click a Pareto point -> the design view, .adm download. Screenshots go to
$TWISTBEAM_SCREENSHOTS (docs/img to refresh the docs' pictures) or the test's tmp folder.
Plus the job store (restart, cancel) and the CLI's checks without a browser."""

from __future__ import annotations

import json
import math
import os
import re
import time
from pathlib import Path

import pytest

from tests.webapp_server import app_server, browser_missing, chromium_page

pytestmark = pytest.mark.mbs


@pytest.fixture(scope="module")
def shots(tmp_path_factory) -> Path:
    d = os.environ.get("TWISTBEAM_SCREENSHOTS")
    return Path(d) if d else tmp_path_factory.mktemp("shots")


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    why = browser_missing()
    if why:
        pytest.skip(why)
    out = tmp_path_factory.mktemp("app")
    with app_server(out) as (url, proc), chromium_page() as page:
        page.goto(url)
        page.wait_for_selector("#resp-beam_mass_kg", timeout=60_000)
        yield page, url, out, proc


def _text(page, sel: str) -> str:
    return page.locator(sel).inner_text()


def _inputs(page) -> dict[str, float]:
    out = {}
    for name in ("L_upper", "L_lower", "T", "R"):
        sel = f'[id=\'{{"name":"{name}","type":"var-input"}}\']'
        out[name] = float(page.locator(sel).input_value())
    return out


def _wait_change(page, sel: str, old: str, timeout: float = 20.0) -> str:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        now = _text(page, sel)
        if now != old:
            return now
        page.wait_for_timeout(50)
    raise AssertionError(f"{sel} did not change from {old!r}")


def test_slider_moves_responses(served, shots) -> None:
    page, *_ = served
    mass0 = float(_text(page, "#resp-beam_mass_kg"))
    roll0 = float(_text(page, "#resp-roll_stiffness_Nm_per_deg"))
    assert mass0 == pytest.approx(8.363, abs=0.01)  # the baseline beam (docs/surrogate.md)
    track = page.locator('[id=\'{"name":"T","type":"var-slider"}\'] .dash-slider-track')
    box = track.bounding_box()
    page.mouse.click(box["x"] + 0.1 * box["width"], box["y"] + box["height"] / 2)
    mass = float(_wait_change(page, "#resp-beam_mass_kg", f"{mass0:.4g}"))
    roll = float(_text(page, "#resp-roll_stiffness_Nm_per_deg"))
    T = _inputs(page)["T"]
    assert 4.0 <= T < 5.0  # a tenth along 4..7 mm
    # mass of a thin wall scales with T (area = midline x T): the independent check
    assert mass / mass0 == pytest.approx(T / 5.5, rel=0.01)
    assert roll < roll0  # thinner wall: softer twist, less roll stiffness
    page.click("#stroke-scale >> text=displacements x 5")
    page.wait_for_selector("#suspension-graph .gtitle >> text=/displacements x 5/",
                           timeout=10_000)
    page.mouse.move(5, 5)  # no tooltip in the picture
    page.wait_for_timeout(300)
    page.screenshot(path=str(shots / "webapp_design.png"), full_page=True)


def test_bad_value_shows_rule(served, shots) -> None:
    page, *_ = served
    before = _text(page, "#responses-table")
    sel = '[id=\'{"name":"T","type":"var-input"}\']'
    page.fill(sel, "9")
    page.press(sel, "Enter")
    page.wait_for_selector("#design-message.error", timeout=10_000)
    msg = _text(page, "#design-message")
    assert "T = 9 mm" in msg and "rule" in msg and "7 mm" in msg, msg
    assert "Traceback" not in page.content()
    assert page.locator(sel).evaluate("e => e.closest('.invalid') !== null")  # marked
    assert _text(page, "#responses-table") == before  # the last good design stays shown
    page.screenshot(path=str(shots / "webapp_bad_value.png"))
    page.fill(sel, "abc")
    page.press(sel, "Enter")
    page.wait_for_function("document.querySelector('#design-message').innerText"
                           ".includes('must be a number')", timeout=10_000)
    page.fill(sel, "6.5")  # the server is alive and takes the next good value
    page.press(sel, "Enter")
    page.wait_for_selector("#design-message.ok", timeout=10_000)
    assert "T 6.50" in _text(page, "#design-message")


def test_tiny_optimisation_and_pareto_click(served, shots) -> None:
    page, _url, out, _ = served
    message_before = _text(page, "#design-message")
    page.click("#tabs >> text=Optimise")
    page.fill("#opt-pop", "2")  # below NSGA-II's minimum: refused before any job starts
    page.click("#opt-run")
    page.wait_for_function("document.querySelector('#opt-message').innerText.length > 0",
                           timeout=10_000)
    msg = _text(page, "#opt-message")
    # the project's one format: field = value: rule
    assert "pop_size = 2" in msg and ">= 4" in msg.replace("greater than or equal to", ">="), msg
    assert not (out / "jobs").exists() or not any((out / "jobs").iterdir())
    page.fill("#opt-pop", "8")
    page.fill("#opt-gen", "2")
    page.click("#opt-run")
    page.wait_for_function("document.querySelector('#opt-status').innerText"
                           ".startsWith('done')", timeout=90_000)
    page.wait_for_selector("#picks-table", timeout=10_000)
    assert re.search(r"\bA\b", _text(page, "#picks-table"))
    page.screenshot(path=str(shots / "webapp_optimise.png"), full_page=True)
    (job,) = [p for p in (out / "jobs").iterdir() if "optimise" in p.name]
    result = json.loads((job / "result.json").read_text())
    assert len(result["population"]) == 8 and result["front"]
    # click the first non-dominated point: plotly picks the point under the mouse
    pt = page.locator("#pareto-graph .scatterlayer .trace .point").first
    box = pt.bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)  # plotly takes the clicked point from its hover state
    page.wait_for_timeout(300)
    page.mouse.click(x, y)
    page.wait_for_selector("#section-graph", timeout=10_000)  # back in the Design tab
    _wait_change(page, "#design-message", message_before)  # the loaded design is evaluated
    page.wait_for_timeout(200)
    shown = _inputs(page)
    designs = [e["design_mm"] for e in result["population"]]
    # the inputs show the clicked design itself (2 decimals of mm), not a slider-snapped one
    assert any(all(math.isclose(shown[k], d[k], abs_tol=0.0051) for k in shown)
               for d in designs), (shown, designs)


def test_download_adm(served, tmp_path) -> None:
    page, *_ = served
    page.click("#tabs >> text=Design")
    with page.expect_download(timeout=20_000) as dl:
        page.click("#export-adm")
    path = tmp_path / dl.value.suggested_filename
    dl.value.save_as(path)
    text = path.read_text()
    assert path.suffix == ".adm"
    # the dataset of the design shown, written independently here with the library
    from twistbeam.design import Design
    from twistbeam.export.adams import to_adm
    from twistbeam.surrogate import load_shipped
    from twistbeam.suspension.template import baseline_template

    d = Design.from_mm(*_inputs(page).values())
    want = to_adm(load_shipped().predict(d), origin=tuple(baseline_template().beam_origin),
                  title="twistbeam lumped-compliance torsion beam: twistbeam_design")
    # the inputs show 2 decimals of mm: compare the structure and the part count
    assert text.count("PART/") == want.count("PART/") > 0
    assert text.splitlines()[0] == want.splitlines()[0] and text.rstrip().endswith("END")


def test_vehicle_upload_used_or_refused(served, tmp_path) -> None:
    """A vehicle file whose beam the shipped surrogate does not fit is refused with the
    library's message; one with the baseline beam and stiffer coil springs is used: the roll
    stiffness rises, the beam mass does not change."""
    from importlib import resources

    from twistbeam.suspension.template import baseline_template

    page, *_ = served
    page.click("#tabs >> text=Design")
    page.click("#baseline-button")
    page.wait_for_function("document.querySelector('#resp-beam_mass_kg').innerText === '8.363'",
                           timeout=10_000)
    upload = "#vehicle-upload input[type=file]"
    estate = Path(str(resources.files("twistbeam") / "data" / "vehicles" / "midsize_estate.json"))
    page.set_input_files(upload, str(estate))
    page.wait_for_selector("#vehicle-message.error", timeout=20_000)
    msg = _text(page, "#vehicle-message")
    assert "not loaded" in msg and "1200 (surrogate) vs 1350" in msg, msg
    # the same vehicle as a hardpoint table + properties: built, then refused the same way
    data = estate.parent
    page.set_input_files(upload, [str(data / "midsize_estate_hardpoints.csv"),
                                  str(data / "midsize_estate_properties.toml")])
    page.wait_for_function("document.querySelector('#vehicle-message').innerText !== "
                           f"{json.dumps(msg)}", timeout=20_000)
    msg2 = _text(page, "#vehicle-message")
    assert "not loaded" in msg2 and "1200 (surrogate) vs 1350" in msg2, msg2
    roll0 = float(_text(page, "#resp-roll_stiffness_Nm_per_deg"))
    d = baseline_template().model_dump()
    d["name"] = "stiff springs"
    for side in ("left", "right"):
        if d.get(side):
            d[side]["spring"]["rate"] *= 2.0
    car = tmp_path / "stiff.json"
    car.write_text(json.dumps(d))
    page.set_input_files(upload, str(car))
    page.wait_for_selector("#vehicle-message.ok", timeout=20_000)
    assert "stiff springs" in _text(page, "#vehicle-info")
    roll = float(_wait_change(page, "#resp-roll_stiffness_Nm_per_deg", f"{roll0:.4g}"))
    assert roll > roll0
    assert _text(page, "#resp-beam_mass_kg") == "8.363"


def test_bad_requests_do_not_stop_the_server(served) -> None:
    """Garbage and unknown callbacks posted to the update endpoint get an HTTP error, a bad
    design posted as a real callback gets the inline rule; the page keeps working."""
    import urllib.error
    import urllib.request

    page, url, *_ = served
    post = url + "_dash-update-component"
    for body in (b"not json", json.dumps({"output": "nope.children", "outputs": {},
                                           "inputs": [], "changedPropIds": []}).encode()):
        req = urllib.request.Request(post, data=body,
                                     headers={"Content-Type": "application/json"})
        with pytest.raises(urllib.error.HTTPError) as e:
            urllib.request.urlopen(req, timeout=20)
        assert 400 <= e.value.code < 600
        assert b"Traceback" not in e.value.read()
    with urllib.request.urlopen(url, timeout=20) as r:  # still serving
        assert r.status == 200 and b"twistbeam" in r.read()
    page.click("#tabs >> text=Design")
    sel = '[id=\'{"name":"R","type":"var-input"}\']'
    page.fill(sel, "1e9")
    page.press(sel, "Enter")
    # the first rule broken is the legs' (the apex arc no longer fits), named as such
    page.wait_for_function("document.querySelector('#design-message').innerText"
                           ".includes('arc tangent length')", timeout=10_000)
    assert "Traceback" not in page.content()


# -- the job store without a browser ---------------------------------------------------------


def test_jobs_survive_restart_and_cancel(tmp_path) -> None:
    from twistbeam.webapp.jobs import JobStore, OptimiseParams

    store = JobStore(tmp_path / "jobs")
    big = store.submit("optimise", OptimiseParams(pop_size=50, n_gen=50))
    t0 = time.monotonic()
    while store.status(big).state == "queued" and time.monotonic() - t0 < 60:
        time.sleep(0.1)
    assert store.status(big).state == "running"
    pid = store.status(big).pid
    st = store.cancel(big)
    assert st.state == "cancelled"
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)
    # a new store on the same folder (a server restart) sees the job as it was left
    again = JobStore(tmp_path / "jobs")
    assert [s.id for s in again.jobs()] == [big]
    assert again.status(big).state == "cancelled"
    # a job whose process vanished without finishing is reported, not left 'running'
    d = tmp_path / "jobs" / big
    (d / "status.json").write_text(json.dumps({"state": "running", "pid": pid}))
    assert again.status(big).state == "interrupted"


def test_cli_app_rejects_bad_port_and_warns_on_exposure() -> None:
    import importlib

    from typer.testing import CliRunner

    from twistbeam.cli import COMMAND_MODULES
    from twistbeam.cli.app import app
    from twistbeam.webapp.server import is_loopback

    for m in COMMAND_MODULES:
        importlib.import_module(m)
    r = CliRunner().invoke(app, ["app", "--port", "70000"])
    assert r.exit_code == 2 and "--port = 70000" in r.output and "rule" in r.output
    assert is_loopback("127.0.0.1") and is_loopback("::1") and is_loopback("localhost")
    assert not is_loopback("0.0.0.0") and not is_loopback("192.168.1.5")


def test_cli_app_refuses_a_surrogate_that_does_not_fit_the_vehicle(tmp_path) -> None:
    """A vehicle with another beam and no surrogate of its own: refused before serving."""
    import importlib

    from typer.testing import CliRunner

    from tests.test_vehicle import _vehicle
    from twistbeam.cli import COMMAND_MODULES
    from twistbeam.cli.app import app

    for m in COMMAND_MODULES:
        importlib.import_module(m)
    car = tmp_path / "car.json"
    _vehicle().save(car)
    r = CliRunner().invoke(app, ["app", "--port", "0", "--suspension", str(car)])
    assert r.exit_code == 2, r.output
    assert "1200 (surrogate) vs 1180" in r.output and "twistbeam campaign" in r.output


# -- the engine, shapes and exports without a browser ----------------------------------------


@pytest.fixture(scope="module")
def engine():
    from twistbeam.webapp.engine import DesignEngine

    return DesignEngine()


def test_pose_follows_the_imposed_stroke_and_arms_stay_rigid(engine) -> None:
    import numpy as np

    from twistbeam.webapp.shapes import exaggerate, suspension_shape

    res = engine.baseline
    for mode, right in (("opposite", -1.0), ("parallel", 1.0)):
        pose = engine.pose(res, 0.04, mode)
        dz = {s: pose.arm_pos[s][2] - pose.arm_ref[s][2] for s in ("left", "right")}
        assert dz["left"] == pytest.approx(0.04, abs=1e-9)  # the wheel-centre driver
        assert dz["right"] == pytest.approx(0.04 * right, abs=1e-9)
        shape = suspension_shape(engine.template, res.design, res.beam, pose)
        ref = suspension_shape(engine.template, res.design, res.beam)
        for a, b in zip(shape.lines, ref.lines, strict=True):
            if a.group in ("arm", "wheel") and a.group == b.group:
                # pivot -> wheel centre: one rigid body, its length unchanged [mm]
                la = np.linalg.norm(a.points[-1] - a.points[0])
                lb = np.linalg.norm(b.points[-1] - b.points[0])
                assert la == pytest.approx(lb, abs=1e-6)
        big = exaggerate(shape, ref, 5.0)
        k = next(i for i, ln in enumerate(shape.lines) if ln.group == "arm")
        np.testing.assert_allclose(big.lines[k].points - ref.lines[k].points,
                                   5.0 * (shape.lines[k].points - ref.lines[k].points))


def test_exports_read_back(engine, tmp_path) -> None:
    import csv
    import io

    from twistbeam.design import DESIGN_SPACE, load_design
    from twistbeam.lumped.beam import LumpedBeam
    from twistbeam.webapp.exports import export

    d = DESIGN_SPACE.from_normalised([0.3, -0.2, 0.5, -0.4])
    res = engine.evaluate(d)
    f = export("design", res, engine.template)
    (tmp_path / f.filename).write_text(f.content)
    back = load_design(tmp_path / f.filename)
    assert back.as_array() == pytest.approx(d.as_array(), abs=1e-12)
    assert LumpedBeam.model_validate_json(export("beam", res, engine.template).content) == res.beam
    rows = list(csv.DictReader(io.StringIO(export("kc", res, engine.template).content)))
    assert len(rows) == 41 and float(rows[-1]["stroke_left_mm"]) == pytest.approx(40.0)
    assert float(rows[-1]["left_toe_deg"]) == pytest.approx(
        math.degrees(res.stroke.wheels["left"].toe[-1]), rel=1e-8)
    adm = export("adm", res, engine.template).content
    parts = [ln for ln in adm.splitlines() if ln.startswith("PART/")]
    assert adm.rstrip().endswith("END") and len(parts) == res.beam.n + 1  # links + ground


@pytest.mark.fe
def test_verify_job_identifies_the_design_from_coarse_fe(tmp_path, monkeypatch) -> None:
    """The Verify tab's job on an asymmetric design, coarse FE (about 20-50 s): progress
    reaches the end, the FE-identified beam has the exact section mass, and its K&C agree with
    the surrogate's (trained on the finer FE) within a few per cent."""
    from twistbeam.design import Design
    from twistbeam.lumped.beam import LumpedBeam
    from twistbeam.section import STEEL, Section
    from twistbeam.surrogate.reference import polygon_geometry
    from twistbeam.webapp.jobs import JobStore, VerifyParams

    monkeypatch.setenv("TWISTBEAM_CACHE", str(tmp_path / "fe-cache"))
    store = JobStore(tmp_path / "jobs")
    d = Design(0.07, 0.09, 0.005, 0.015)
    job = store.submit("verify", VerifyParams(design_m=d.as_array().tolist(), fe_level="coarse"))
    t0 = time.monotonic()
    while store.status(job).state not in ("done", "failed", "interrupted"):
        assert time.monotonic() - t0 < 400, store.progress(job).text
        time.sleep(0.5)
    assert store.status(job).state == "done", store.status(job).message
    assert store.progress(job).fraction == 1.0
    r = store.result(job)
    beam = LumpedBeam.load(store.dir(job) / r["fe"]["beam_file"])
    g = polygon_geometry(Section(d))
    assert beam.mass == pytest.approx(g.area * STEEL.rho * 1.2, rel=1e-4)
    fe, model = r["fe"]["responses"], r["model"]["responses"]
    assert fe["roll_stiffness_Nm_per_deg"] == pytest.approx(
        model["roll_stiffness_Nm_per_deg"], rel=0.03)
    assert len(r["fe"]["curves"]["toe_deg"]) == 41

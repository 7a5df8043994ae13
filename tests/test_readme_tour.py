"""The README's five-minute tour, run as written (docs examples are tests).

The tour block is parsed from README.md, so a new or changed line is tested without editing
this file. Lines are run in a scratch copy of `examples/` through the `twistbeam` application
(every command module registered, as the entry point does). The lines that need minutes of FE
(`fe`, `identify`) run in the `slow` test (`pytest -m slow`); the fast test gives the later
lines the beam the shipped surrogate predicts for the same design instead. Lines not run here
are listed in NOT_RUN with the test that covers them; a listed line that disappears from the
README fails the test too.
"""

from __future__ import annotations

import importlib
import json
import re
import shlex
import shutil
import tomllib
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
SLOW = ("twistbeam fe ", "twistbeam identify ")
NOT_RUN = {
    "twistbeam app": "serves the web app until stopped; tests/test_webapp.py drives it in Chromium",
    "twistbeam validate fe | lumped": "several minutes of FE each; tests/test_fe.py, "
                                      "tests/test_lumped.py, tests/test_reference.py",
    "twistbeam campaign": "hours of FE; tests/test_surrogate.py runs the campaign machinery",
}


def tour_lines() -> list[str]:
    """The commands of the README's tour block (comments and `source` stripped)."""
    text = README.read_text()
    block = re.search(r"## Five-minute tour.*?```sh\n(.*?)```", text, re.S)
    assert block, "README.md has no '## Five-minute tour' sh block"
    lines = [ln.split("#")[0].strip() for ln in block.group(1).splitlines()]
    return [ln for ln in lines if ln and not ln.startswith("source ")]


@dataclass
class Result:
    returncode: int
    stdout: str
    stderr: str


def _run(line: str) -> Result:
    """One tour line through the `twistbeam` application, in the current directory."""
    from typer.testing import CliRunner

    from twistbeam.cli import COMMAND_MODULES
    from twistbeam.cli.app import app

    for m in COMMAND_MODULES:
        importlib.import_module(m)
    args = shlex.split(line)
    assert args[0] == "twistbeam", line
    r = CliRunner().invoke(app, args[1:], prog_name="twistbeam", terminal_width=200)
    err = "" if r.exception is None or isinstance(r.exception, SystemExit) else repr(
        r.exception)
    return Result(r.exit_code, r.stdout, (r.stderr or "") + err)


@pytest.fixture()
def workdir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A scratch copy of examples/, made the working directory, with its own FE cache."""
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("TWISTBEAM_CACHE", str(tmp_path / "cache"))
    return tmp_path


def _my_design():
    from twistbeam.design import load_design

    return load_design(ROOT / "examples" / "my_design.toml")


def test_tour_lists_are_current():
    lines = tour_lines()
    for prefix in (*NOT_RUN, *SLOW):
        assert any(ln.startswith(prefix.rstrip()) for ln in lines), f"'{prefix}' not in tour"
    # the design file shown in the README is the shipped example, value for value
    shown = re.search(r"`examples/my_design.toml`:\n\n```toml\n(.*?)```", README.read_text(),
                      re.S)
    assert shown and tomllib.loads(shown.group(1)) == tomllib.loads(
        (ROOT / "examples" / "my_design.toml").read_text())


def _check_outputs(line: str, r: Result, cwd: Path) -> None:
    """What each tour line must produce, beyond exit status 0."""
    out = " ".join(r.stdout.split())
    if line == "twistbeam --help":
        for cmd in ("section", "fe", "identify", "kc", "export", "evaluate", "optimise"):
            assert re.search(rf"\b{cmd}\b", out), cmd
    elif line == "twistbeam section":
        # the baseline section of docs/section.md: area 887.757 mm^2, J 8800.84 mm^4
        assert "887.757" in out and "8800.84" in out
    elif line.startswith("twistbeam section --normalised"):
        assert (cwd / "s.png").stat().st_size > 10_000
    elif line.startswith("twistbeam kc") and "opposite" in line:
        m = json.loads((cwd / "results" / "kc" / "opposite_stroke.json").read_text())["metrics"]
        assert 300 < m["roll_stiffness_Nm_per_deg"] < 600  # docs/suspension.md: 344-540 box
        assert m["roll_stiffness_beam_share_Nm_per_deg"] > 0
    elif line.startswith("twistbeam kc") and "lateral" in line:
        m = json.loads((cwd / "results" / "kc" / "lateral_force.json").read_text())["metrics"]
        assert any(k.startswith("lateral_steer") for k in m)
    elif line.startswith("twistbeam export adm"):
        adm = (cwd / "beam.adm").read_text()
        beam = json.loads((cwd / "beam.json").read_text())
        assert adm.count("PART/") >= beam["n"]
    elif line.startswith("twistbeam evaluate"):
        res = json.loads((cwd / "results.json").read_text())["results"]
        assert [x["name"] for x in res] == ["baseline", "light", "heavy"]
        base = res[0]
        assert base["mass_kg"] == pytest.approx(8.363, abs=1e-3)  # README Table 3 baseline
        assert res[1]["mass_kg"] < base["mass_kg"] < res[2]["mass_kg"]
        assert not any(x["error"] for x in res)


def _runnable(lines: list[str]) -> list[str]:
    return [ln for ln in lines if not any(ln.startswith(p) for p in NOT_RUN)]


@pytest.mark.mbs
def test_readme_tour_fast_lines(workdir: Path):
    from twistbeam.surrogate import load_shipped

    # stand-in for the `identify` line (minutes of FE, run in the slow test): the shipped
    # surrogate's beam for the same design
    load_shipped().predict(_my_design()).save(workdir / "beam.json")
    for line in _runnable(tour_lines()):
        if line.startswith(SLOW):
            continue
        r = _run(line)
        assert r.returncode == 0, f"{line}\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}"
        assert "Traceback" not in r.stderr, line
        _check_outputs(line, r, workdir)


@pytest.mark.slow
@pytest.mark.fe
@pytest.mark.mbs
def test_readme_tour_as_written(workdir: Path):
    """Every runnable line in order, `fe` and `identify` included (minutes of FE)."""
    for line in _runnable(tour_lines()):
        r = _run(line)
        assert r.returncode == 0, f"{line}\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}"
        _check_outputs(line, r, workdir)
    beam = json.loads((workdir / "beam.json").read_text())
    assert beam["provenance"]["fe_settings"] is not None  # identified from its own FE

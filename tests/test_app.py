"""The interactive explorer, driven headless: sliders -> evaluation -> redraw; save buttons."""

from __future__ import annotations

import importlib

import pytest
from typer.testing import CliRunner

from twistbeam.lumped.theory import theory_lumped_beam

pytestmark = pytest.mark.mbs


@pytest.fixture(scope="module")
def explorer(tmp_path_factory):
    from twistbeam.app import Explorer

    return Explorer(theory_lumped_beam, "beam theory", tmp_path_factory.mktemp("app"))


def test_slider_moves_design_and_responses(explorer) -> None:
    base = explorer.baseline.responses
    explorer.sliders["T"].set_val(-1.0)  # thinnest wall: lighter and softer in roll
    cur = explorer.current
    assert pytest.approx(4.0e-3) == cur.design.T
    assert cur.responses["beam_mass_kg"] < base["beam_mass_kg"]
    assert cur.responses["roll_stiffness_Nm_per_deg"] < base["roll_stiffness_Nm_per_deg"]
    # the view shows the physical value next to the normalised one
    assert "(4.0 mm)" in explorer.sliders["T"].valtext.get_text()
    texts = [c.get_text().get_text() for c in explorer.ax_table.tables[0].get_celld().values()]
    assert f"{cur.responses['beam_mass_kg']:.4g}" in texts


def test_baseline_button_and_save(explorer, tmp_path) -> None:
    explorer._reset()
    assert explorer.current.responses == pytest.approx(explorer.baseline.responses)
    paths = explorer.save()
    assert [p.suffix for p in paths] == [".toml", ".json", ".adm"]
    assert all(p.stat().st_size > 0 for p in paths)
    png = explorer.snapshot(tmp_path / "view.png")
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_cli_needs_display_or_snapshot(monkeypatch, tmp_path) -> None:
    from twistbeam.cli import COMMAND_MODULES
    from twistbeam.cli.app import app

    for m in COMMAND_MODULES:
        importlib.import_module(m)
    monkeypatch.delenv("DISPLAY", raising=False)
    r = CliRunner().invoke(app, ["app", "--beam-model", "theory"])
    assert r.exit_code == 2 and "--snapshot" in r.output
    r = CliRunner().invoke(app, ["app", "--beam-model", "theory", "--normalised", "0,0,1,0",
                                 "--snapshot", str(tmp_path / "v.png")])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "v.png").exists()

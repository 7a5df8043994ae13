"""The command line: help, the section and mesh commands, clear errors with exit status 2."""

from __future__ import annotations

import importlib
import math
import re

import pytest
from typer.testing import CliRunner

from twistbeam.cli import COMMAND_MODULES
from twistbeam.cli.app import app

for _m in COMMAND_MODULES:
    importlib.import_module(_m)

runner = CliRunner()


def test_help_lists_commands() -> None:
    r = runner.invoke(app, ["--help"])
    assert r.exit_code == 0
    for cmd in ("section", "mesh", "run", "validate"):
        assert cmd in r.output


def test_section_command_prints_and_draws(tmp_path) -> None:
    out = tmp_path / "s.png"
    r = runner.invoke(app, ["section", "--normalised", "0.5,-0.5,0,0.2", "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert "torsion constant J" in r.output and "mm^4" in r.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_section_command_reads_design_file(tmp_path) -> None:
    f = tmp_path / "d.toml"
    f.write_text('units = "mm"\nL_upper = 100\nL_lower = 70\nT = 6\nR = 15\n')
    r = runner.invoke(app, ["section", "--design", str(f), "-o", str(tmp_path / "s.png")],
                      terminal_width=200)
    assert r.exit_code == 0, r.output
    rows = {m.group(1).strip(): float(m.group(2)) for m in re.finditer(
        r"[│|]\s*([^│|]+?)\s*[│|]\s*([-+0-9.e]+)\s*[│|]", r.output)}
    # the file's values, not the baseline's
    assert (rows["L_upper"], rows["L_lower"], rows["T"], rows["R"]) == (100, 70, 6, 15)
    # constant wall: area = midline length x T, midline = (L_u - R) + (L_l - R) + R pi / 2
    # for the 90 deg V (tangent length R / tan 45 deg = R), independent of sectionproperties
    midline = (100 - 15) + (70 - 15) + 15 * math.pi / 2
    assert rows["midline length"] == pytest.approx(midline, rel=1e-4)
    assert rows["area A"] == pytest.approx(midline * 6, rel=2e-3)


def test_bad_design_exits_2_with_rule(tmp_path) -> None:
    f = tmp_path / "d.toml"
    f.write_text('units = "mm"\nL_upper = 100\nL_lower = 70\nT = 16\nR = 15\n')
    r = runner.invoke(app, ["section", "--design", str(f)])
    assert r.exit_code == 2
    assert "T = 16 mm" in r.output and "T < R" in r.output
    r = runner.invoke(app, ["section", "--normalised", "0,0,0"])
    assert r.exit_code == 2 and "four comma-separated" in r.output


def test_mesh_command_writes_vtk(tmp_path) -> None:
    r = runner.invoke(app, ["mesh", "--n-links", "6", "-o", str(tmp_path / "m.vtu")])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "m.vtu").stat().st_size > 1000

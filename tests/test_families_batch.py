"""Batch input with `family` and `material` columns (examples/families.csv): every row is
checked up front; the open V in S355 goes through the V's beam models, the plain U in S355
through its own shipped surrogate, a V or a plain U of another library material through the
same models scaled to it (`twistbeam.surrogate.material_scale`); the others get their mass
and a refusal, never the V's surrogate."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest
from tolerances import TEXT

from twistbeam.batch import BatchDesign, BatchInputError, load_batch, load_batch_all
from twistbeam.batch_families import REFUSED_RULE, FamilyDesign
from twistbeam.design import Design
from twistbeam.sections import FAMILIES

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
HEADER = ("name,family,material,L_upper,L_lower,T,R,web_mm,height_mm,flange_mm,T_mm,R_mm,"
          "leg_mm\n")


def _write(tmp_path: Path, text: str, name: str = "in.csv") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def test_examples_file_has_every_family_and_loads():
    rows = load_batch_all(EXAMPLES / "families.csv")
    assert {r.family if isinstance(r, FamilyDesign) else "open_v" for r in rows} == set(FAMILIES)
    v = [r for r in rows if isinstance(r, BatchDesign)]
    assert len(v) == 1 and v[0].tagged and v[0].design == Design.from_mm(85, 85, 5.5, 20)
    others = {r.name: r for r in rows if isinstance(r, FamilyDesign)}
    assert others["v_dp800"].family == "open_v" and others["v_dp800"].material == "DP800"
    assert others["hat_aluminium"].section.material.rho == 2700.0
    # the commands that evaluate V designs only refuse the file, naming each other row
    with pytest.raises(BatchInputError) as e:
        load_batch(EXAMPLES / "families.csv")
    assert str(e.value).count(REFUSED_RULE) == len(others)
    assert "u_plain" in str(e.value) and "tube_flattened" in str(e.value)


def test_todays_batch_files_load_as_before():
    rows = load_batch_all(EXAMPLES / "designs.csv")
    assert all(isinstance(r, BatchDesign) and not r.tagged for r in rows)
    assert [r.design for r in rows] == [r.design for r in load_batch(EXAMPLES / "designs.csv")]


@pytest.mark.parametrize("row,where", [
    ("u1,u_hat,S355,,,,,100,70,0,4,5,", "u_hat.R_mm = 5: rule 'R_mm - T_mm/2 >= 1 T_mm"),
    ("u1,u_hat,S355,,,,,100,70,0,4,x,", "u_hat.R_mm = 'x': rule 'a valid number"),
    ("u1,u_hat,S355,85,,,,100,70,0,4,10,", "u_hat.L_upper = 85: rule 'a known field"),
    ("u1,box,S355,,,,,100,70,0,4,10,", "family = 'box': rule 'one of open_v, u_hat"),
    ("u1,u_hat,S235,,,,,100,70,0,4,10,", "material = 'S235': rule 'one of S355"),
    ("v1,open_v,DP800,85,85,4,3,,,,,,", "open_v.T_mm: T = 4 mm, R = 3 mm: rule 'T < R'"),
    ("v1,open_v,S355,85,85,,20,,,,,,", "field T: missing"),
    ("d1,down_v,S355,,,,,,,,5.5,20,20", "down_v.leg_mm = 20: rule 'leg_mm - R_mm/tan"),
])
def test_bad_family_rows_name_row_field_value_rule(tmp_path, row, where):
    with pytest.raises(BatchInputError) as e:
        load_batch_all(_write(tmp_path, HEADER + row + "\n"))
    msg = str(e.value)
    assert "row 1 (line 2)" in msg and where in msg, msg


def test_cli_evaluates_the_v_and_the_u_in_any_material_and_refuses_the_others(tmp_path):
    from typer.testing import CliRunner

    from twistbeam.cli import COMMAND_MODULES
    from twistbeam.cli.app import app

    for m in COMMAND_MODULES:
        __import__(m)
    src = _write(tmp_path, HEADER + "v,open_v,S355,85,85,5.5,20,,,,,,\n"
                 "v_al,open_v,6082-T6,85,85,5.5,20,,,,,,\n"
                 "u,u_hat,6082-T6,,,,,100,70,0,4,10,\n"
                 "u_steel,u_hat,S355,,,,,100,70,0,4,10,\n"
                 "hat,u_hat,6082-T6,,,,,100,70,25,4,12,\n"
                 "hat_ok,u_hat,S355,,,,,100,70,25,4,10,\n")
    out = tmp_path / "o.csv"
    r = CliRunner().invoke(app, ["evaluate", str(src), "-o", str(out)])
    # a row not evaluated (the hat off its surrogate's bend radius) is a failed row
    assert r.exit_code == 1, r.output
    assert "not evaluated" in r.output and "Traceback" not in r.output
    got = {row["name"]: row for row in csv.DictReader(out.open())}
    # the same V without family columns: the same numbers (the V's path is untouched)
    plain = _write(tmp_path, "L_upper,L_lower,T,R,name\n85,85,5.5,20,v\n", "plain.csv")
    ref_out = tmp_path / "ref.csv"
    CliRunner().invoke(app, ["evaluate", str(plain), "-o", str(ref_out)])
    (ref,) = list(csv.DictReader(ref_out.open()))
    assert {k: v for k, v in got["v"].items() if k in ref} == ref
    assert got["v"]["family"] == "open_v" and got["v"]["error"] == ""
    # the aluminium V: the V's surrogate scaled to 6082-T6; its mass the steel V's x 2700 /
    # 7850 (the links' mass is density x the same geometry), weld fatigue on FAT 36
    va = got["v_al"]
    assert va["error"] == "" and "scaled to 6082-T6" in va["beam_model"]
    assert float(va["mass_kg"]) == pytest.approx(float(ref["mass_kg"]) * 2700 / 7850, rel=TEXT)
    assert float(va["roll_stiffness_Nm_per_deg"]) < float(ref["roll_stiffness_Nm_per_deg"])
    # the aluminium U: the U's surrogate (trained on S355) scaled; the steel U unscaled. A
    # constant wall on lines and arcs: mass T x midline length x density x L exactly
    sec = FAMILIES["u_hat"](FAMILIES["u_hat"].Params(web_mm=100.0, height_mm=70.0,
                                                     flange_mm=0.0, T_mm=4.0, R_mm=10.0))
    for name, rho in (("u", 2700.0), ("u_steel", 7850.0)):
        u = got[name]
        assert u["family"] == "u_hat" and u["error"] == ""
        assert u["beam_model"].startswith("family surrogate")
        assert ("scaled to 6082-T6" in u["beam_model"]) == (name == "u")
        assert float(u["mass_kg"]) == pytest.approx(
            sec.thickness * sec.path.length * rho * 1.2, rel=TEXT)
        assert float(u["roll_stiffness_Nm_per_deg"]) > 0 and float(u["stress_peak_MPa"]) > 0
    # a hat at R 10 mm: the hat's own surrogate; at R 12 mm none covers it (the hat's holds
    # R at 10 mm): not evaluated, its mass from area x density x beam length
    ok = got["hat_ok"]
    assert ok["error"] == "" and ok["beam_model"].startswith("family surrogate")
    assert float(ok["roll_stiffness_Nm_per_deg"]) > 0
    h = got["hat"]
    assert "not evaluated" in h["error"] and "R_mm" in h["error"] and "'hat'" in h["error"]
    assert h["roll_stiffness_Nm_per_deg"] == ""
    assert float(h["mass_kg"]) == pytest.approx(float(h["area_mm2"]) * 1e-6 * 2700 * 1.2,
                                                rel=TEXT)

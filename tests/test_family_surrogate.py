"""The family surrogate (`twistbeam.surrogate.family_model`) and the family campaign's DOE, on
closed-form training beams (no FE; about a second): the normalisation, the exact links, the
refusals; and the merged front over families against a brute-force dominance check."""

from __future__ import annotations

import numpy as np
import pytest
from tolerances import ROUNDOFF, ROUNDOFF_LONG

from twistbeam.errors import InputError
from twistbeam.lumped.beam import Hinge, LumpedBeam, TwistSpring
from twistbeam.lumped.provenance import SYNTHETIC, Provenance
from twistbeam.lumped.theory import links_from_geometry
from twistbeam.optimise.families import FamilyPoint, merged_front
from twistbeam.sections import make_section
from twistbeam.surrogate.family_campaign import (
    box,
    family_samples,
    normalised,
    params_of,
    surrogate_variables,
)
from twistbeam.surrogate.family_model import FamilySurrogate, FamilySurrogateError
from twistbeam.surrogate.model import SurrogateSettings

N = 4  # links: the surrogate's layout does not depend on n


def _beam(sec) -> LumpedBeam:
    """A closed-form lumped beam of a U: springs exactly the surrogate's reference values
    (E I c / l, G P T^3 / 3 / l with Wagner's cubic term E Iw-like 1e3 theta^3), hinges on
    the centroid, prismatic links."""
    g, m = sec.wall_geometry, sec.material
    ell = sec.template.length / N
    c = 1.0 - g.Ixz**2 / (g.Ix * g.Iz)
    kt = m.G * sec.thin_walled_J() / ell
    th = np.linspace(0.0, np.radians(2.0), 9)
    hinges = [Hinge(point=[g.centroid[0], -sec.template.length / 2 + (i + 1) * ell,
                           g.centroid[1]], kx=m.E * g.Ix * c / ell, kz=m.E * g.Iz * c / ell,
                    twist=TwistSpring(kind="table", angles=th.tolist(),
                                      moments=(kt * th + 1e3 * th**3).tolist()))
              for i in range(N - 1)]
    links = links_from_geometry(g.area, g.centroid, g.Ix, g.Iz, g.Ixz, m.rho,
                                sec.template.length, N)
    return LumpedBeam(n=N, length=sec.template.length, hinge_placement="centroid",
                      links=links, hinges=hinges, provenance=Provenance(source=SYNTHETIC))


@pytest.fixture(scope="module")
def surrogate():
    samples = [(s.name, make_section("u_hat", s.params), None)
               for s in family_samples("u_hat", heldout=0)]
    # 'ratio' (the V's normalisation; the families' default is 'log', FAMILY_SETTINGS): the
    # closed-form beams' ratios are exactly 1, which the next test uses
    return FamilySurrogate.fit("u_hat", [(n, sec, _beam(sec)) for n, sec, _ in samples],
                               SurrogateSettings(normalise="ratio"))


def test_doe_covers_the_plain_u_box_and_maps_back():
    names = surrogate_variables("u_hat")
    assert names == ["web_mm", "height_mm", "T_mm", "R_mm"]  # flange held at 0
    lo, hi = box("u_hat")
    samples = family_samples("u_hat", heldout=6)
    assert len(samples) == 31 and {s.role for s in samples} == {"train", "heldout"}
    P = np.array([[s.params[k] for k in names] for s in samples])
    # Box-Behnken: every corner level reached (the whole box is feasible, R >= 1.5 T_max)
    assert np.allclose(P.min(axis=0), lo) and np.allclose(P.max(axis=0), hi)
    for s in samples:
        assert s.params["flange_mm"] == 0.0
        # exact identity up to the 1e-9 mm rounding of the stored parameters
        assert params_of("u_hat", normalised("u_hat", s.params)) == pytest.approx(
            s.params, rel=ROUNDOFF_LONG)


def test_reference_normalisation_makes_closed_form_beams_exact(surrogate):
    # the training springs are the reference values, so every ratio the RBF sees is 1 (and
    # the twist secant ratio a smooth function): a design between the training points is
    # predicted to round-off in bending, its links are the exact section's
    sec = make_section("u_hat", dict(web_mm=87.0, height_mm=61.0, flange_mm=0.0, T_mm=3.7,
                                     R_mm=12.5))
    truth, pred = _beam(sec), surrogate.predict(sec)
    for p, t in zip(pred.hinges, truth.hinges, strict=True):
        assert p.kx == pytest.approx(t.kx, rel=ROUNDOFF_LONG)
        assert p.kz == pytest.approx(t.kz, rel=ROUNDOFF_LONG)
        assert np.allclose(p.point, t.point, rtol=0, atol=1e-12)  # metres
    for p, t in zip(pred.links, truth.links, strict=True):
        assert p.mass == pytest.approx(t.mass, rel=ROUNDOFF)
    # the mass is the family's own: a constant wall on lines and arcs has the area T x its
    # midline length exactly (an arc's ring sector: theta R T), x density x beam length
    assert pred.mass == pytest.approx(sec.thickness * sec.path.length * 7850.0 * 1.2,
                                      rel=ROUNDOFF_LONG)
    assert pred.provenance.family["family"] == "u_hat"
    assert pred.provenance.design_mm is None  # no V design: the V-only models skip it


def test_refuses_what_it_was_not_trained_for(surrogate):
    base = dict(web_mm=100.0, height_mm=70.0, flange_mm=0.0, T_mm=4.0, R_mm=10.0)
    for params, material, words in (
            ({**base, "web_mm": 150.0}, "S355",
             "u_hat.web_mm = 150: rule '60 <= web_mm <= 140' (the surrogate's training"),
            ({**base, "flange_mm": 25.0}, "S355", "u_hat.flange_mm = 25.0: rule '== 0"),
            (base, "6082-T6", "material = '6082-T6'"),
            # S355 keeps the project's 206 GPa, the other steels have EN 1993's 210 GPa
            (base, "DP800", "material = 'DP800' (E 2.1e+11 Pa")):
        with pytest.raises(FamilySurrogateError) as e:
            surrogate.predict(make_section("u_hat", params, material))
        assert words in str(e.value) and "\n" not in str(e.value)
        assert isinstance(e.value, InputError)


def test_save_and_load_give_the_same_predictions(surrogate, tmp_path):
    path = surrogate.save(tmp_path / "u.json")
    again = FamilySurrogate.load(path)
    sec = make_section("u_hat", dict(web_mm=120.0, height_mm=50.0, flange_mm=0.0, T_mm=5.0,
                                     R_mm=15.0))
    assert again.id == surrogate.id
    p, q = surrogate.predict(sec), again.predict(sec)
    assert [h.twist.moment(0.01) for h in p.hinges] == [h.twist.moment(0.01) for h in q.hinges]


def test_merged_front_is_the_brute_force_non_dominated_set():
    rng = np.random.default_rng(3)
    pts = [FamilyPoint(f, [0.0] * 4, {}, float(m), float(d), {}, [float(g)])
           for f, m, d, g in zip(rng.choice(["open_v", "u_hat"], 60), rng.uniform(4, 9, 60),
                                 rng.uniform(0, 1, 60), rng.uniform(-1, 0.3, 60),
                                 strict=True)]
    front, picks = merged_front(pts)
    ok = [i for i, p in enumerate(pts) if p.satisfied]

    def dominated(i: int) -> bool:
        a = pts[i]
        return any(pts[j].mass_kg <= a.mass_kg and pts[j].f2 <= a.f2
                   and (pts[j].mass_kg < a.mass_kg or pts[j].f2 < a.f2) for j in ok)

    assert sorted(front.tolist()) == [i for i in ok if not dominated(i)]
    a = pts[picks.A]
    assert a.mass_kg == min(pts[i].mass_kg for i in front)


def test_family_commands_refuse_bad_input_in_one_line(tmp_path):
    from typer.testing import CliRunner

    from twistbeam.cli import COMMAND_MODULES
    from twistbeam.cli.app import app

    for m in COMMAND_MODULES:
        __import__(m)
    r = CliRunner().invoke(app, ["family", "optimise", "--families", "open_v,box",
                                 "--out", str(tmp_path / "o")])
    assert r.exit_code == 2 and "--families" in r.output and "open_v,box" in r.output
    assert "Traceback" not in r.output
    r = CliRunner().invoke(app, ["family", "optimise", "--materials", "S355,S235",
                                 "--out", str(tmp_path / "o")])
    assert r.exit_code == 2 and "--materials" in r.output and "S235" in r.output, r.output
    assert "names among S355" in r.output and "Traceback" not in r.output
    r = CliRunner().invoke(app, ["family", "campaign", "--family", "spoon",
                                 "--out", str(tmp_path / "c")])
    assert r.exit_code == 2 and "family = 'spoon'" in r.output, r.output

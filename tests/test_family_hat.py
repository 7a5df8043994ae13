"""The hat's surrogate ('hat': the U family with flanges, `UHatParams.SURROGATE_VARIANTS`):
its plan covers the hat's box, the shipped file loads beside the plain U's (each its own
name, box and id), a held-out FE design is predicted within the held-out error measured by
`twistbeam family validate`, and bad hat parameters are refused with field, value and rule.
No FE; about a second (the surrogates refit from their files)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from twistbeam.errors import InputError
from twistbeam.lumped.beam import LumpedBeam
from twistbeam.sections import make_section
from twistbeam.sections.rules import MIN_FLANGE_MM
from twistbeam.surrogate.family_campaign import (
    box,
    family_samples,
    section_family,
    space_filling_order,
    surrogate_names,
    surrogate_variables,
)
from twistbeam.surrogate.family_model import FamilySurrogateError, load_shipped_family
from twistbeam.surrogate.validate import lumped_errors

DATA = Path(__file__).parent / "data"
#: the held-out design kept for this test: its FE-identified beam (the campaign's, stress
#: model dropped) and the surrogate's held-out errors measured on it by `twistbeam family
#: validate` (docs/results/families/hat_validation/errors.json)
HELDOUT = json.loads((DATA / "hat_heldout.json").read_text())


@pytest.fixture(scope="module")
def hat():
    sur = load_shipped_family("hat")
    assert sur is not None
    return sur


def test_the_hat_plan_covers_the_hat_box_and_only_hats():
    assert "hat" in surrogate_names() and section_family("hat") == "u_hat"
    assert surrogate_variables("hat") == ["web_mm", "height_mm", "flange_mm", "T_mm"]
    assert surrogate_variables("u_hat") == ["web_mm", "height_mm", "T_mm", "R_mm"]  # as before
    lo, hi = box("hat")
    samples = family_samples("hat")
    assert len(samples) == 31
    P = np.array([[s.params[k] for k in surrogate_variables("hat")] for s in samples])
    assert np.allclose(P.min(axis=0), lo) and np.allclose(P.max(axis=0), hi)
    for s in samples:  # every design a hat at the fixed bend, its rules met
        assert s.params["R_mm"] == 10.0 and s.params["flange_mm"] > 0
        assert make_section("u_hat", s.params).surrogate_name() == "hat"
    # the box's flange starts at the rule's smallest flange at R 10: a 12 mm flat
    assert lo[2] == 10.0 + MIN_FLANGE_MM
    # the space-filling order: the centre first, then every training design once
    order = space_filling_order("hat", samples)
    assert order[0] == "bb24" and sorted(order) == sorted(s.name for s in samples
                                                         if s.role == "train")


def test_shipped_surrogates_load_side_by_side(hat):
    u = load_shipped_family("u_hat")
    assert u is not None and u.name == "u_hat" and hat.name == "hat"
    assert hat.family == u.family == "u_hat" and hat.id != u.id
    # the plain U's shipped surrogate keeps its id (its file was not retrained)
    assert u.id == "0c501e3a55ce8658"
    assert hat.meta["samples"] == len(hat.samples) >= 6


def test_a_held_out_design_is_within_its_measured_error(hat):
    # the FE-identified beam of a design the surrogate was not trained on; tolerance: the
    # surrogate's held-out error on this design as measured by the validation, +1e-6 for
    # the float path (the same numbers, so a retrained or broken surrogate fails)
    truth = LumpedBeam.model_validate(HELDOUT["beam"])
    pred = hat.predict(hat.section(HELDOUT["params"]))
    assert hat.id == HELDOUT["surrogate_id"]  # the errors were measured on this surrogate
    err, got = HELDOUT["errors"], lumped_errors(pred, truth)
    assert got["kx_rel"] <= err["kx"] + 1e-6
    assert got["kz_rel"] <= err["kz"] + 1e-6
    assert got["twist_rel"] <= err["twist"] + 1e-6
    # and the measured errors are those the docs state as the held-out maxima
    assert max(err.values()) <= HELDOUT["stated_max"]
    # the mass is exact: the family's own wall, not interpolated
    assert pred.mass == pytest.approx(truth.mass, rel=1e-9)


def test_bad_hat_parameters_are_refused_with_field_value_and_rule(hat):
    base = dict(web_mm=100.0, height_mm=70.0, flange_mm=28.0, T_mm=4.0, R_mm=10.0)
    for params, words in (
            # the manufacturing rule: a flange is 0 or keeps a 12 mm flat beyond its bend
            ({**base, "flange_mm": 15.0}, "u_hat.flange_mm = 15: rule 'flange_mm = 0 or"),
            ({**base, "flange_mm": -1.0}, "u_hat.flange_mm = -1"),
            ({**base, "flange_mm": "wide"}, "u_hat.flange_mm = 'wide'")):
        with pytest.raises(InputError) as e:
            make_section("u_hat", params)
        assert words in str(e.value) and "\n" not in str(e.value)
    for params, words in (
            # outside the hat surrogate's box, and off its fixed bend radius
            ({**base, "flange_mm": 40.0}, "u_hat.flange_mm = 40: rule '22 <= flange_mm <= 35'"),
            ({**base, "web_mm": 150.0}, "u_hat.web_mm = 150: rule '60 <= web_mm <= 140'"),
            ({**base, "R_mm": 12.0}, "u_hat.R_mm = 12.0: rule '== 10 (the 'hat' surrogate "
                                     "holds it fixed"),
            # a plain U is not the hat surrogate's
            ({**base, "flange_mm": 0.0}, "u_hat.flange_mm = 0: rule '22 <= flange_mm")):
        with pytest.raises(FamilySurrogateError) as e:
            hat.predict(make_section("u_hat", params))
        assert words in str(e.value) and "\n" not in str(e.value)
        assert isinstance(e.value, InputError)
    # and the plain U's surrogate names the hat's when asked for a hat
    u = load_shipped_family("u_hat")
    assert u is not None
    with pytest.raises(FamilySurrogateError, match="this section's surrogate is 'hat'"):
        u.predict(make_section("u_hat", base))


def test_the_families_tab_evaluates_a_hat_by_the_hat_surrogate(tmp_path):
    """The web app's Families tab (`webapp.pages.families.metrics_of`, no browser) sends a hat
    to the `hat` surrogate, as `twistbeam evaluate` does (`evaluate_family_design` given the
    two surrogates by their names): the same record, value for value (one code path, one
    beam: equal to the last bit). Before, the tab looked the hat up under its family's name
    and showed 'no surrogate'."""
    from twistbeam.batch_families import FamilyDesign, evaluate_family_design
    from twistbeam.webapp.pages.families import metrics_of, section_of
    from twistbeam.webapp.session import SessionState, Workspace

    ws = Workspace(tmp_path / "out")
    session = SessionState(id="t")
    engine = ws.engine(session.vehicle)
    params = dict(web_mm=100.0, height_mm=70.0, flange_mm=28.0, T_mm=4.0, R_mm=10.0)
    section = section_of("u_hat", params, "S355", engine.template.beam_template())
    assert section.surrogate_name() == "hat"
    m = metrics_of(ws, session, section, params)
    assert m.responses is not None, m.note
    assert "hat" in m.model
    surs = {"hat": load_shipped_family("hat"), "u_hat": load_shipped_family("u_hat")}
    rec = evaluate_family_design(FamilyDesign("d", "u_hat", "S355", dict(params), "t", section),
                                 section.template, lambda b: engine.evaluate_beam(b)[1], surs,
                                 v_model=engine.beam_model)
    assert not rec["error"]
    assert m.responses == {k: float(v) for k, v in rec.items() if k in m.responses}

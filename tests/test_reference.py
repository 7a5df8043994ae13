"""Reference models of issue 6: full-suspension FE, Craig-Bampton flexible body, the study."""

from __future__ import annotations

import numpy as np
import pytest

from twistbeam.design import DESIGN_SPACE
from twistbeam.mesh import BeamMesh
from twistbeam.reference.curves import toe_camber
from twistbeam.reference.study import COARSE_MESH
from twistbeam.section import STEEL, Section


def _rot(axis: str, a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return {"x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
            "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


def test_toe_camber_definitions():
    a = np.radians(2.0)
    # left wheel turned clockwise seen from above (front towards the car centre) = toe-in
    assert toe_camber(_rot("z", -a) @ [0, 1, 0], +1)[0] == pytest.approx(a)
    assert toe_camber(_rot("z", +a) @ [0, -1, 0], -1)[0] == pytest.approx(a)
    # rigid axle rolled about x by +a (left up): left top leans inward (negative camber),
    # right wheel (down) also negative camber: top leans towards +y, i.e. inward
    assert toe_camber(_rot("x", a) @ [0, 1, 0], +1)[1] == pytest.approx(-a)
    assert toe_camber(_rot("x", a) @ [0, -1, 0], -1)[1] == pytest.approx(+a)
    # the axis' sense does not matter
    assert toe_camber(-(_rot("x", a) @ [0, 1, 0]), +1)[1] == pytest.approx(-a)


@pytest.fixture(scope="module")
def coarse_cb():
    from twistbeam.reference.craig_bampton import reduce_beam, shell_matrices

    mesh = BeamMesh(Section(DESIGN_SPACE.baseline()), COARSE_MESH)
    KM = shell_matrices(mesh, STEEL)
    return mesh, KM, reduce_beam(mesh, STEEL, 8, KM)


@pytest.mark.fe
def test_craig_bampton_static_exact_and_frequencies(coarse_cb):
    import scipy.linalg as sl
    import scipy.sparse.linalg as spla

    from twistbeam.reference.craig_bampton import tied_cantilever

    mesh, KM, cb = coarse_cb
    Kc, Mc = tied_cantilever(mesh, STEEL, KM)
    n = Kc.shape[0]
    for dof in range(6):        # unit load at interface 2, interface 1 clamped
        f = np.zeros(n)
        f[n - 6 + dof] = 1.0
        u_full = spla.spsolve(Kc, f)[n - 6:]
        u_red = np.linalg.solve(cb.K, np.eye(cb.K.shape[0])[:, dof])[:6]
        assert np.allclose(u_red, u_full, rtol=1e-8, atol=1e-8 * np.abs(u_full).max())
    # twist stiffness vs the warping-restrained closed form (both ends restrained)
    p = mesh.section.properties
    L = mesh.length
    mu = np.sqrt(STEEL.G * p.J / (STEEL.E * p.Iw))
    k_theory = STEEL.G * p.J / (L - 2 / mu * np.tanh(mu * L / 2))
    k_fe = 1.0 / np.linalg.inv(cb.K)[4, 4]
    assert k_fe == pytest.approx(k_theory, rel=0.03)
    # vertical bending: cantilever 3 E Ix / L^3 (shear flexibility makes the FE a bit softer)
    kz = 1.0 / np.linalg.inv(cb.K)[2, 2]
    assert kz == pytest.approx(3 * STEEL.E * p.Ix / L**3, rel=0.03)
    w2 = np.sort(spla.eigsh(Kc, k=5, M=Mc, sigma=0, which="LM")[0])
    w2r = sl.eigh(cb.K, cb.M, eigvals_only=True)[:5]
    assert np.allclose(np.sqrt(w2r), np.sqrt(w2), rtol=5e-3)


@pytest.mark.fe
@pytest.mark.mbs
def test_beam_element_fe_matches_lumped_theory_small_stroke():
    """Same physics (beam theory) in two solvers: OpenSees beam elements vs Exudyn lumped."""
    from twistbeam.lumped.theory import theory_lumped_beam
    from twistbeam.reference.flexbody import ExudynAxle
    from twistbeam.reference.fullfe import FullFESettings, FullSuspensionFE
    from twistbeam.reference.springs import with_eq1_springs

    d = DESIGN_SPACE.baseline()
    fe = FullSuspensionFE(d, settings=FullFESettings(beam="beam_elements", n_elements=24))
    c_fe = fe.stroke("opposite", s_max=0.010, step=0.010)
    lm = ExudynAxle(lumped=with_eq1_springs(theory_lumped_beam(d)))
    c_l = lm.stroke("opposite", s_max=0.010, step=0.010)
    assert np.allclose(c_l.camber, c_fe.camber, atol=np.radians(2e-3))
    assert np.allclose(c_l.toe, c_fe.toe, atol=np.radians(2e-3))
    assert np.allclose(c_l.spindle_x, c_fe.spindle_x, atol=2e-5)
    assert c_l.roll_stiffness(0.01) == pytest.approx(c_fe.roll_stiffness(0.01), rel=0.01)
    # stiff arm spokes really are rigid: 10x stiffer changes nothing
    fe10 = FullSuspensionFE(d, settings=FullFESettings(beam="beam_elements", n_elements=24,
                                                       rigid_factor=1e5))
    c10 = fe10.stroke("opposite", s_max=0.010, step=0.010)
    assert np.allclose(c10.toe, c_fe.toe, atol=np.radians(1e-4))
    # left/right mirror symmetry of the opposite stroke
    # (left at +s is the mirror image of right at +s, which is at -s of the left stroke)
    assert np.allclose(c_fe.camber[:, 0], c_fe.camber[::-1, 1], atol=np.radians(1e-4))
    assert np.allclose(c_fe.toe[:, 0], c_fe.toe[::-1, 1], atol=np.radians(1e-4))


@pytest.mark.fe
def test_full_fe_rigid_axle_camber_limit():
    """With a very stiff beam the opposite-stroke camber tends to the rigid-axle value
    -asin(2 s / track) only if the bushings allow the axle to roll freely; here we check the
    beam-element FE converges and is bounded by it (camber between 0 and the rigid limit)."""
    from twistbeam.reference.fullfe import FullFESettings, FullSuspensionFE

    d = DESIGN_SPACE.baseline()
    c = FullSuspensionFE(d, settings=FullFESettings(beam="beam_elements", n_elements=12)) \
        .stroke("opposite", s_max=0.040, step=0.040)
    limit = -np.arcsin(0.080 / c.track)
    assert limit < c.camber[-1, 0] < 0.0
    assert c.fz[-1, 0] > 0 > c.fz[-1, 1]        # bump needs an upward force


@pytest.mark.fe
@pytest.mark.mbs
def test_coarse_study_lumped_within_tolerances(tmp_path):
    """Short coarse-mesh study; tolerances established in docs/validation.md."""
    from twistbeam.reference.study import run_study, write_report

    res = run_study(DESIGN_SPACE.baseline(), coarse=True, step=0.020, n_modes=6)
    md = write_report(res, tmp_path)
    assert md.exists() and (tmp_path / "suspension_opposite.png").exists()
    e = res.errors("lumped")
    assert e["camber"]["rmse_pct"] < 1.0
    assert e["spindle_x"]["rmse_pct"] < 2.0
    assert e["roll_moment"]["rmse_pct"] < 2.0
    assert e["toe"]["rmse_pct"] < 10.0
    assert abs(e["roll_stiffness"]["err_pct"]) < 3.0
    assert abs(e["lateral_toe"]["err_pct"]) < 15.0
    assert res.times["full_fe"] > 10 * res.times["lumped"]

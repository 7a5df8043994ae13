"""The pivot bushing under a large rotation: the Exudyn suspension's connector and the full-FE
reference's corotational bushing against the closed form of a symmetric elastic bush.

Closed form (docs/decisions.md, "Pivot bushing: rotation measure"): a bush symmetric about its
axis and its mid-plane has, in the rotation vector v of the relative rotation (bushing frame),
the elastic energy W = 1/2 v'Kv + O(|v|^4) (no cubic invariant exists), so the moment that holds
a rotation is dW along a spatial virtual rotation -- to second order Kv + 1/2 v x Kv in the
components of the ground-fixed bushing frame (in the arm's rotated axes the same moment reads
Kv - 1/2 v x Kv; every moment below is read in ground axes). The design case: the arm turns
5 deg about the pivot line, 20 deg off the bushing axis. The energy's moment
(`twistbeam.reference.bushing_check.energy_moment`, finite differences) is checked here against
the analytic series and closed-form vertical component; the codes' moments are measured with
its holders (`exudyn_moment`, `opensees_reaction`).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from twistbeam.reference.bushing_check import energy_moment, exudyn_moment, opensees_reaction
from twistbeam.suspension.template import baseline_template

THETA = math.radians(5.0)


def _bushing():
    return baseline_template().left.pivot


def _held_rotation():
    """A 5 deg turn about the global y axis (the baseline car's pivot line)."""
    return Rotation.from_rotvec([0.0, THETA, 0.0])


def _assert_moment(m: np.ndarray, ref: np.ndarray) -> None:
    """Bushing-frame moments [N m]: the first-order components (torsion, conical about y)
    within 0.5 % (their third-order parts, ~theta^2 = 0.8 % of them, differ by formulation),
    the second-order component about the vertical z within 1 % of itself."""
    assert m[:2] == pytest.approx(ref[:2], rel=5e-3)
    assert m[2] == pytest.approx(ref[2], rel=0.01)


def test_closed_form_second_order_moment():
    """The finite-difference moment is Kv + 1/2 v x Kv to third order; the second-order
    part about the bushing's local z (vertical) is 1/2 theta^2 c s (k_conical - k_torsion)."""
    bush = _bushing()
    A = np.asarray(bush.frame)
    K = np.diag(bush.rotational)
    v = A @ _held_rotation().as_rotvec()
    m = A @ energy_moment(bush, THETA)
    series = K @ v + 0.5 * np.cross(v, K @ v)
    assert m == pytest.approx(series, abs=2e-3 * np.linalg.norm(K @ v))
    c, s = v[0] / THETA, v[1] / THETA
    mz = 0.5 * THETA**2 * c * s * (bush.rotational[1] - bush.rotational[0])
    assert m[2] == pytest.approx(mz, rel=0.02)
    assert m[2] > 10.0  # [N m]: not small beside a 1 deg conical moment (200 N m)


@pytest.mark.mbs
def test_suspension_bushing_matches_closed_form():
    """The suspension's pivot bushing (rotations intrinsic) holds the design-case rotation with
    the closed-form moment; the Tait-Bryan (non-intrinsic) measure gets the
    second-order moment about the bushing's vertical axis with the wrong sign."""
    bush = _bushing()
    A = np.asarray(bush.frame)
    ref = A @ energy_moment(bush, THETA)
    m = A @ exudyn_moment(bush, THETA, intrinsic=True)
    _assert_moment(m, ref)
    tb = A @ exudyn_moment(bush, THETA, intrinsic=False)
    assert tb[2] == pytest.approx(-ref[2], rel=0.1)  # the former measure: -14.0 vs +13.5 N m


@pytest.mark.parametrize("planes", ["equal", "unequal"])
def test_reference_bushing_small_motion_is_the_template_stiffness(planes):
    """Linear limit: the corotational double cantilever is the diagonal 6x6 stiffness of the
    template in the bushing frame (each axis alone, no coupling); 'unequal': radial and conical
    rates that differ between the two bending planes (one beam pair per plane)."""
    bush = _bushing()
    if planes == "unequal":
        bush = bush.model_copy(update={"translational": [4e5, 2.5e6, 1.2e6],
                                       "rotational": [458.0, 11459.0, 6000.0]})
    A = np.asarray(bush.frame)
    for i in range(3):
        f, _ = opensees_reaction(bush, "corotational", disp=1e-7 * A[i], steps=1)
        assert A @ f == pytest.approx(1e-7 * bush.translational[i] * np.eye(3)[i],
                                      rel=1e-4, abs=1e-6 * 1e-7 * bush.translational[i])
        _, m = opensees_reaction(bush, "corotational", rotvec=1e-7 * A[i], steps=1)
        assert A @ m == pytest.approx(1e-7 * bush.rotational[i] * np.eye(3)[i], rel=1e-4,
                                      abs=1e-6 * 1e-7 * bush.rotational[i])


def test_reference_bushing_large_rotation_matches_closed_form():
    """The design-case rotation: the reference's corotational bushing needs the closed-form
    moment (second-order part within 1 %); the former zeroLength bushing leaves
    that part out (moment = Kv, its second-order part ~0 when the rotation comes in one
    direction)."""
    bush = _bushing()
    A = np.asarray(bush.frame)
    v = _held_rotation().as_rotvec()
    ref = A @ energy_moment(bush, THETA)
    _, m = opensees_reaction(bush, "corotational", rotvec=v)
    _assert_moment(A @ m, ref)
    _, mz = opensees_reaction(bush, "zero_length", rotvec=v)
    assert abs((A @ mz)[2]) < 0.05 * abs(ref[2])

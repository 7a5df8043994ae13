"""The pivot bushing under a large rotation: the Exudyn suspension's connector and the full-FE
reference's corotational bushing against the closed form of a symmetric elastic bush.

Closed form (docs/decisions.md, "Pivot bushing: rotation measure"): a bush symmetric about its
axis and its mid-plane has, in the rotation vector v of the relative rotation (bushing frame),
the elastic energy W = 1/2 v'Kv + O(|v|^4) (no cubic invariant exists), so the moment that holds
a rotation is dW along a spatial virtual rotation -- to second order Kv + 1/2 v x Kv. The design
case: the arm turns 5 deg about the pivot line, 20 deg off the bushing axis.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from twistbeam.suspension.template import baseline_template

THETA = math.radians(5.0)


def _bushing():
    return baseline_template().left.pivot


def _held_rotation():
    """A 5 deg turn about the global y axis (the baseline car's pivot line)."""
    return Rotation.from_rotvec([0.0, THETA, 0.0])


def _closed_form_moment(bush, rot: Rotation) -> np.ndarray:
    """Spatial moment [N m] (vehicle axes) that holds `rot`: central differences of
    W = 1/2 v'Kv, v = the rotation vector in the bushing frame."""
    A = np.asarray(bush.frame)          # rows: bushing axes
    K = np.diag(bush.rotational)

    def W(r: Rotation) -> float:
        v = A @ r.as_rotvec()
        return 0.5 * float(v @ K @ v)

    h = 1e-6
    return np.array([(W(Rotation.from_rotvec(h * e) * rot) - W(Rotation.from_rotvec(-h * e) * rot))
                     / (2 * h) for e in np.eye(3)])


def test_closed_form_second_order_moment():
    """The finite-difference moment is Kv + 1/2 v x Kv to third order; the second-order
    part about the bushing's local z (vertical) is 1/2 theta^2 c s (k_conical - k_torsion)."""
    bush = _bushing()
    A = np.asarray(bush.frame)
    K = np.diag(bush.rotational)
    v = A @ _held_rotation().as_rotvec()
    m = A @ _closed_form_moment(bush, _held_rotation())
    series = K @ v + 0.5 * np.cross(v, K @ v)
    assert m == pytest.approx(series, abs=2e-3 * np.linalg.norm(K @ v))
    c, s = v[0] / THETA, v[1] / THETA
    mz = 0.5 * THETA**2 * c * s * (bush.rotational[1] - bush.rotational[0])
    assert m[2] == pytest.approx(mz, rel=0.02)
    assert m[2] > 10.0  # [N m]: not small beside a 1 deg conical moment (200 N m)


def _exudyn_holding_moment(intrinsic: bool) -> np.ndarray:
    """The suspension's pivot bushing (`model.pivot_bushing`; intrinsic=False: the former single
    non-intrinsic connector) between the ground and a body held at the design-case rotation by
    a very stiff spring: the moment the holder needs."""
    import exudyn as exu
    from exudyn.itemInterface import (
        MarkerBodyRigid,
        ObjectConnectorRigidBodySpringDamper,
        ObjectGround,
    )
    from exudyn.utilities import RigidBodyInertia

    from twistbeam.suspension.model import _ground_connector, pivot_bushing

    bush = _bushing()
    c = np.asarray(bush.centre)
    R = _held_rotation().as_matrix()
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    g = mbs.AddObject(ObjectGround())
    d = mbs.CreateRigidBody(referencePosition=c.tolist(),
                            inertia=RigidBodyInertia(mass=1.0, inertiaTensor=np.eye(3)),
                            nodeType=exu.NodeType.RotationRxyz, returnDict=True, show=False)
    body = int(d["bodyNumber"])
    if intrinsic:
        pivot_bushing(mbs, g, body, bush, c)
    else:
        _ground_connector(mbs, g, body, np.asarray(bush.frame).T, c, c,
                          bush.stiffness_matrix(), intrinsic=False)
    mh = mbs.AddMarker(MarkerBodyRigid(bodyNumber=g, localHT=exu.HT(rotation=R.tolist(),
                                                                      translation=c.tolist())))
    mb = mbs.AddMarker(MarkerBodyRigid(bodyNumber=body, localPosition=[0.0, 0.0, 0.0]))
    hold = mbs.AddObject(ObjectConnectorRigidBodySpringDamper(
        markerNumbers=[mh, mb], stiffness=np.diag([1e8] * 6).tolist(),
        useIntrinsicFormulation=True))
    mbs.Assemble()
    s = exu.SimulationSettings()
    s.staticSolver.newton.relativeTolerance = 1e-10
    s.staticSolver.newton.absoluteTolerance = 1e-8
    s.staticSolver.numberOfLoadSteps = 10
    s.staticSolver.verboseMode = 0
    s.solution.file.write = False
    mbs.SolveStatic(s)
    # the holder's torque (its marker-0 frame = R) acts against the bushing
    return -R @ np.asarray(mbs.GetObjectOutput(hold, exu.OutputVariableType.TorqueLocal))


@pytest.mark.mbs
def test_suspension_bushing_matches_closed_form():
    """The suspension's pivot bushing (rotations intrinsic) holds the design-case rotation with
    the closed-form moment; the Tait-Bryan (non-intrinsic) measure gets the
    second-order moment about the bushing's vertical axis with the wrong sign."""
    bush = _bushing()
    A = np.asarray(bush.frame)
    ref = A @ _closed_form_moment(bush, _held_rotation())
    m = A @ _exudyn_holding_moment(intrinsic=True)
    assert m == pytest.approx(ref, abs=0.01 * abs(ref[2]) + 1e-3 * np.linalg.norm(ref))
    tb = A @ _exudyn_holding_moment(intrinsic=False)
    assert tb[2] == pytest.approx(-ref[2], rel=0.1)  # the former measure: -14.0 vs +13.5 N m


def _opensees_bushing(bushing_kind: str, rotvec=None, disp=None, steps: int = 10):
    """The full-FE reference's bushing (`FullSuspensionFE._bushing`) on a free pivot node:
    impose a rotation vector (translations free) or a displacement (rotations free); return
    the node's reaction (force, moment) = what holds it, vehicle axes."""
    import openseespy.opensees as ops

    from twistbeam.design import Design
    from twistbeam.reference.fullfe import FullFESettings, FullSuspensionFE, _Tags

    bush = _bushing()
    fe = FullSuspensionFE(Design.from_mm(85, 85, 5.5, 20),
                          settings=FullFESettings(bushing=bushing_kind))  # type: ignore[arg-type]
    ops.wipe()
    ops.model("basic", "-ndm", 3, "-ndf", 6)
    fe._t = _Tags()
    piv = fe._node(bush.centre)
    fe._bushing(bush, piv)
    ops.timeSeries("Linear", 1)
    ops.pattern("Plain", 1, 1)
    if rotvec is not None:
        for i in range(3):
            ops.sp(piv, 4 + i, float(rotvec[i]))
    else:
        for i in range(3):
            ops.sp(piv, 1 + i, float(disp[i]))
    ops.constraints("Transformation")
    ops.numberer("RCM")
    ops.system("UmfPack")
    ops.test("NormDispIncr", 1e-14, 50, 0)
    ops.algorithm("Newton")
    ops.integrator("LoadControl", 1.0 / steps)
    ops.analysis("Static")
    assert ops.analyze(steps) == 0
    ops.reactions()
    r = np.asarray(ops.nodeReaction(piv))  # the support reaction on the node = what holds it
    return r[:3], r[3:]


def test_reference_bushing_small_motion_is_the_template_stiffness():
    """Linear limit: the corotational double cantilever is the diagonal 6x6 stiffness of the
    template in the bushing frame (each axis alone, no coupling)."""
    bush = _bushing()
    A = np.asarray(bush.frame)
    for i in range(3):
        f, _ = _opensees_bushing("corotational", disp=1e-7 * A[i], steps=1)
        assert A @ f == pytest.approx(1e-7 * bush.translational[i] * np.eye(3)[i],
                                      rel=1e-4, abs=1e-6 * 1e-7 * bush.translational[i])
        _, m = _opensees_bushing("corotational", rotvec=1e-7 * A[i], steps=1)
        assert A @ m == pytest.approx(1e-7 * bush.rotational[i] * np.eye(3)[i], rel=1e-4,
                                      abs=1e-6 * 1e-7 * bush.rotational[i])


def test_reference_bushing_large_rotation_matches_closed_form():
    """The design-case rotation: the reference's corotational bushing needs the closed-form
    moment (within 0.5 % of the second-order part); the former zeroLength bushing leaves
    that part out (moment = Kv, its second-order part ~0 when the rotation comes in one
    direction)."""
    bush = _bushing()
    A = np.asarray(bush.frame)
    v = _held_rotation().as_rotvec()
    ref = A @ _closed_form_moment(bush, _held_rotation())
    _, m = _opensees_bushing("corotational", rotvec=v)
    assert A @ m == pytest.approx(ref, abs=0.005 * abs(ref[2]) + 2e-3 * np.linalg.norm(ref))
    _, mz = _opensees_bushing("zero_length", rotvec=v)
    assert abs((A @ mz)[2]) < 0.05 * abs(ref[2])

"""The lumped-compliance linkage beam as Exudyn rigid bodies joined by spring-loaded ball joints.

`add_lumped_beam(mbs, beam, origin)` adds the n rigid links of a `LumpedBeam` to an Exudyn
`MainSystem` and joins every pair of neighbours at its hinge point by

- an `ObjectJointSpherical` (exact ball joint, Lagrange multipliers), and
- an `ObjectConnectorRigidBodySpringDamper` carrying the three rotational springs: x and z
  linear (kx, kz), y the nonlinear `TwistSpring` (kind 'eq1' or 'table'), as an Exudyn
  *symbolic* user function (evaluated in C++; measured 1.8 ms vs 5.4 ms for the same
  20-step twist solve as a Python user function, linear springs without user function
  1.2 ms; `docs/suspension.md`).

Hinge angle (the definition every spring uses). Each hinge has two frames with the beam-frame
axes, one fixed to link i and one to link i+1, coincident in the design position. The hinge
angles (theta_x, theta_y, theta_z) are the Tait-Bryan (Rxyz) angles of the relative rotation
A_i^T A_{i+1} of link i+1 with respect to link i, expressed in link i's hinge frame (Exudyn's
non-intrinsic formulation). For small rotations they reduce to the components of the relative
rotation vector, i.e. for small bending theta_x, theta_z are the relative bending rotations
and theta_y is the relative twist; for pure twist theta_y is exact at any angle. The hinge
moment on link i+1 is -(kx theta_x, M_y(theta_y), kz theta_z) in link i's hinge frame.

Frames and units: the beam frame of `twistbeam.lumped.beam` (x fwd, y along, z up) is placed
with its axes parallel to the global axes and its origin at `origin` [m]. SI throughout.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from twistbeam.lumped.beam import LumpedBeam, TwistSpring

# Smallest angle fed to the power law a x^b (both IfThenElse branches are evaluated).
_X_MIN = 1e-12


@dataclass
class ChainHandles:
    """Exudyn item numbers of one lumped beam in a `MainSystem`.

    nodes, bodies: per link (index 0 = low-y end, link n-1 = high-y end).
    com_markers: per link, a MarkerBodyRigid at the link's mass centre (node position).
    hinge_markers: per hinge i, (marker on link i, marker on link i+1) at the hinge point.
    joints: per hinge, the ObjectJointSpherical number.
    springs: per hinge, the ObjectConnectorRigidBodySpringDamper number (rotational springs).
    origin: global position of the beam frame origin [m].
    twist_kind: the TwistSpring kind the springs were built for ('eq1' or 'table').
    """

    nodes: list[int]
    bodies: list[int]
    com_markers: list[int]
    hinge_markers: list[tuple[int, int]]
    joints: list[int]
    springs: list[int]
    origin: np.ndarray
    twist_kind: str
    table_sizes: list[int] = field(default_factory=list)
    # symbolic user functions and their named variables must stay alive with the model
    _keep: list = field(default_factory=list, repr=False)
    _table_vars: list = field(default_factory=list, repr=False)

    @property
    def first_body(self) -> int:
        """Body number of link 0 (the low-y, right-hand end link)."""
        return self.bodies[0]

    @property
    def last_body(self) -> int:
        """Body number of link n-1 (the high-y, left-hand end link)."""
        return self.bodies[-1]

    @property
    def end_bodies(self) -> tuple[int, int]:
        """(link 0, link n-1) body numbers."""
        return self.bodies[0], self.bodies[-1]

    def compatible(self, beam: LumpedBeam) -> bool:
        """True if `update(mbs, beam)` can set this beam's springs without rebuilding."""
        if beam.n != len(self.bodies) or not beam.hinges:
            return False
        kinds = {h.twist.kind for h in beam.hinges}
        if kinds != {self.twist_kind}:
            return False
        if self.twist_kind == "table":
            return [len(h.twist.angles) for h in beam.hinges] == self.table_sizes
        return True

    def update(self, mbs, beam: LumpedBeam) -> None:
        """Set new spring values (same n, twist-spring kind and table sizes) in place.

        Geometry and masses are not changed (a static K&C test does not use masses; hinge
        points must be those the chain was built with). Raises ValueError otherwise.
        """
        if not self.compatible(beam):
            raise ValueError("LumpedBeam: rule 'update() needs the same n, twist-spring kind "
                             "and table sizes as the built chain' (rebuild the model)")
        for i, h in enumerate(beam.hinges):
            mbs.SetObjectParameter(self.springs[i], "stiffness", _stiffness(h.kx, h.twist, h.kz))
            if self.twist_kind == "eq1":
                mbs.SetObjectParameter(self.springs[i], "offset", _eq1_offset(h.twist))
            else:
                for var, values in zip(self._table_vars[i], _pchip_arrays(h.twist), strict=True):
                    var.SetVector(values.tolist())


def _stiffness(kx: float, twist: TwistSpring, kz: float) -> list[list[float]]:
    # translations are held by the spherical joint: zero translational stiffness
    return np.diag([0.0, 0.0, 0.0, kx, twist.initial_stiffness, kz]).tolist()


def _eq1_offset(t: TwistSpring) -> list[float]:
    # the 'offset' vector is unused by the connector when a user function is given; it carries
    # the Eq. 1 parameters to the shared symbolic function, so updates need no re-recording
    return [t.a, t.b, t.c1, t.c2, 0.0, 0.0]


def _pchip_arrays(t: TwistSpring) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Breakpoints [rad], values [N m] and slopes [N m/rad] of the table's PCHIP curve."""
    x = np.asarray(t.angles, dtype=float)
    p = t._pchip()
    return x, p(x), p.derivative()(x)


def _eq1_function():
    import exudyn as exu

    esym = exu.symbolic

    def twist_eq1(mbs, t, itemNumber, displacement, rotation, velocity, angularVelocity,
                  stiffness, damping, rotJ0, rotJ1, offset):
        th = rotation[1]
        x = esym.abs(th)
        k = stiffness[4, 4]
        a, b, c1, c2 = offset[0], offset[1], offset[2], offset[3]
        w = (x - c1) / (c2 - c1)
        power = a * esym.pow(esym.max(x, _X_MIN), b)
        f = esym.IfThenElse(x < c1, k * x,
                            esym.IfThenElse(x < c2, (1.0 - w) * k * x + w * power, power))
        return [0.0, 0.0, 0.0, stiffness[3, 3] * rotation[0], esym.sign(th) * f,
                stiffness[5, 5] * rotation[2]]

    return twist_eq1


def _table_function(xs, ys, ds, n_pts: int):
    """Symbolic PCHIP (cubic Hermite) through named vectors xs, ys, ds; odd in the angle."""
    import exudyn as exu

    esym = exu.symbolic

    def twist_table(mbs, t, itemNumber, displacement, rotation, velocity, angularVelocity,
                    stiffness, damping, rotJ0, rotJ1, offset):
        th = rotation[1]
        x = esym.abs(th)
        # beyond the last point: linear with the end slope (as TwistSpring.moment)
        f = ys[n_pts - 1] + ds[n_pts - 1] * (x - xs[n_pts - 1])
        for j in range(n_pts - 2, -1, -1):
            h = xs[j + 1] - xs[j]
            s = (x - xs[j]) / h
            h00 = (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s)
            h10 = s * (1.0 - s) * (1.0 - s)
            h01 = s * s * (3.0 - 2.0 * s)
            h11 = s * s * (s - 1.0)
            cubic = h00 * ys[j] + h10 * h * ds[j] + h01 * ys[j + 1] + h11 * h * ds[j + 1]
            f = esym.IfThenElse(x < xs[j + 1], cubic, f)
        return [0.0, 0.0, 0.0, stiffness[3, 3] * rotation[0], esym.sign(th) * f,
                stiffness[5, 5] * rotation[2]]

    return twist_table


def add_lumped_beam(mbs, beam: LumpedBeam, origin: Sequence[float] = (0.0, 0.0, 0.0)
                    ) -> ChainHandles:
    """Add the n rigid links and n-1 spring-loaded ball joints of `beam` to `mbs`.

    Each link is a rigid body with an Rxyz rotation node at its mass centre (mass [kg] and
    inertia about the mass centre [kg m^2] from the LumpedBeam); `origin` [m] is the global
    position of the beam frame origin (beam axes = global axes). Returns the item numbers.
    The caller assembles and solves; nothing is constrained to ground here.
    """
    import exudyn as exu
    from exudyn.itemInterface import MarkerBodyRigid
    from exudyn.utilities import RigidBodyInertia

    origin = np.asarray(origin, dtype=float).reshape(3)
    kinds = {h.twist.kind for h in beam.hinges}
    if len(kinds) != 1:
        raise ValueError(f"LumpedBeam twist springs: kinds {sorted(kinds)}: rule 'all hinges "
                         "use the same TwistSpring kind'")
    kind = kinds.pop()
    nodes, bodies, com_markers = [], [], []
    for link in beam.links:
        com = np.asarray(link.com, dtype=float)
        d = mbs.CreateRigidBody(
            referencePosition=(origin + com).tolist(),
            inertia=RigidBodyInertia(mass=link.mass, inertiaTensor=link.inertia_tensor()),
            nodeType=exu.NodeType.RotationRxyz, returnDict=True, show=False)
        nodes.append(int(d["nodeNumber"]))
        bodies.append(int(d["bodyNumber"]))
        com_markers.append(int(mbs.AddMarker(MarkerBodyRigid(bodyNumber=d["bodyNumber"],
                                                              localPosition=[0.0, 0.0, 0.0]))))
    handles = ChainHandles(nodes=nodes, bodies=bodies, com_markers=com_markers, hinge_markers=[],
                           joints=[], springs=[], origin=origin, twist_kind=kind)
    for i, h in enumerate(beam.hinges):
        p = np.asarray(h.point, dtype=float)
        m0 = mbs.AddMarker(MarkerBodyRigid(
            bodyNumber=bodies[i], localPosition=(p - beam.links[i].com).tolist()))
        m1 = mbs.AddMarker(MarkerBodyRigid(
            bodyNumber=bodies[i + 1], localPosition=(p - beam.links[i + 1].com).tolist()))
        add_hinge(mbs, int(m0), int(m1), h, handles)
    return handles


def add_hinge(mbs, marker0: int, marker1: int, hinge, handles: ChainHandles) -> None:
    """Join two rigid markers (hinge frames) by a ball joint with the hinge's springs.

    marker0 is on the lower-y side (link i), marker1 on the higher-y side (link i+1); the hinge
    angle is defined in the module docstring. Appends to `handles.hinge_markers/joints/springs`.
    """
    import exudyn as exu
    from exudyn.advancedUtilities import CreateSymbolicUserFunction
    from exudyn.itemInterface import ObjectConnectorRigidBodySpringDamper, ObjectJointSpherical

    if hinge.twist.kind != handles.twist_kind:
        raise ValueError(f"hinge twist spring kind {hinge.twist.kind!r}: rule 'same kind as the "
                         f"chain ({handles.twist_kind!r})'")
    i = len(handles.springs)
    handles.hinge_markers.append((marker0, marker1))
    handles.joints.append(int(mbs.AddObject(ObjectJointSpherical(
        markerNumbers=[marker0, marker1]))))
    if hinge.twist.kind == "eq1":
        if not handles._keep:
            # one recording serves every eq1 hinge: its parameters travel in 'offset'
            handles._keep.append(CreateSymbolicUserFunction(
                mbs, _eq1_function(), "springForceTorqueUserFunction",
                itemTypeName="ObjectConnectorRigidBodySpringDamper"))
        uf = handles._keep[0]
        offset = _eq1_offset(hinge.twist)
    else:
        esym = exu.symbolic
        xs, ys, ds = _pchip_arrays(hinge.twist)
        tag = f"{id(handles)}_{i}"
        vx = esym.Vector(f"tx{tag}", xs.tolist())
        vy = esym.Vector(f"ty{tag}", ys.tolist())
        vd = esym.Vector(f"td{tag}", ds.tolist())
        uf = CreateSymbolicUserFunction(
            mbs, _table_function(vx, vy, vd, len(xs)), "springForceTorqueUserFunction",
            itemTypeName="ObjectConnectorRigidBodySpringDamper")
        handles._keep.append(uf)
        handles._table_vars.append((vx, vy, vd))
        handles.table_sizes.append(len(xs))
        offset = [0.0] * 6
    handles.springs.append(int(mbs.AddObject(ObjectConnectorRigidBodySpringDamper(
        markerNumbers=[marker0, marker1], stiffness=_stiffness(hinge.kx, hinge.twist, hinge.kz),
        offset=offset, useIntrinsicFormulation=False, springForceTorqueUserFunction=uf))))

"""The axle in Exudyn with a linear flexible-body beam (Craig-Bampton FFRF), or a lumped beam.

`ExudynAxle` builds the rigid parts of `SuspensionGeometry` -- two rigid trailing arms with their
spindles (one rigid body each), pivot bushings (RigidBodySpringDamper, six uncoupled springs in
the bushing frame, non-intrinsic formulation), vertical coil springs (CartesianSpringDamper, z
only, as in the full FE) and wheel-centre stroke drivers (JointGeneric constraining only the
vertical displacement of the wheel centre; x, y and all rotations free) -- and joins a beam to
the arms with fixed joints:
  - 'flexible': the shell beam reduced by `craig_bampton.reduce_beam`, as an
    ObjectFFRFreducedOrder whose floating frame is the low-y interface (right arm side); the
    high-y interface is a MarkerSuperElementRigid on its end ring. Large rigid motion, linear
    deformation: the ADAMS/Flex analogue of the paper.
  - 'lumped': a `LumpedBeam` through `twistbeam.mbs.chain.add_lumped_beam` (same suspension
    parts, so the study isolates the beam model; `twistbeam.suspension` builds the production
    lumped model).
Exudyn gets our own reduced matrices: the shell has 6 DOF per node, so its FEMinterface cannot
reduce it; we hand ObjectFFRFreducedOrderInterface a duck-typed FEM object with the translational
mode basis and lumped nodal masses (for the inertia terms) and then set the reduced K and M.
Responses use the definitions of `twistbeam.reference.curves`. SI units.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.sparse as sp

from twistbeam.reference.craig_bampton import CraigBamptonBeam
from twistbeam.reference.curves import LateralCurves, StrokeCurves, toe_camber
from twistbeam.reference.geometry import SuspensionGeometry, baseline_geometry


class _FEMData:
    """The few FEMinterface members ObjectFFRFreducedOrderInterface reads."""

    def __init__(self, cb: CraigBamptonBeam, frame_origin: np.ndarray) -> None:
        self.modeBasis = {"matrix": cb.translation_basis(), "type": "HCBmodes"}
        self._nodes = cb.nodes - frame_origin
        self.postProcessingModes: dict = {}
        m = np.repeat(cb.node_mass, 3)
        self._M = sp.diags(m).tocsr()
        self._K = sp.csr_matrix(self._M.shape)

    def GetNodePositionsAsArray(self) -> np.ndarray:
        return self._nodes

    def GetSurfaceTriangles6(self) -> list:
        return []

    def GetSurfaceTriangles(self) -> list:
        return []

    def GetStiffnessMatrix(self, sparse: bool = True):
        return self._K

    def GetMassMatrix(self, sparse: bool = True):
        return self._M


@dataclass
class _SideHandles:
    body: int
    node: int
    driver: int
    driver_marker: int
    patch_marker: int


class ExudynAxle:
    """Quasi-static Exudyn model of the axle with a flexible or lumped beam (see module doc)."""

    def __init__(self, geometry: SuspensionGeometry | None = None, *,
                 flexible: CraigBamptonBeam | None = None, lumped=None) -> None:
        if (flexible is None) == (lumped is None):
            raise ValueError("ExudynAxle: rule 'give exactly one of flexible= or lumped='")
        self.geometry = geometry or baseline_geometry()
        self.kind: Literal["flexible", "lumped"] = "flexible" if flexible is not None else \
            "lumped"
        self.cb = flexible
        self.beam = lumped
        self._build()

    # -- model ------------------------------------------------------------------------------
    def _build(self) -> None:
        import exudyn as exu
        import exudyn.itemInterface as ei  # noqa: N813

        self.SC = exu.SystemContainer()
        mbs = self.mbs = self.SC.AddSystem()
        g = self.geometry
        ground = mbs.AddObject(ei.ObjectGround())
        self._ground = ground
        sides: dict[str, _SideHandles] = {}
        for side in g.sides:
            ref = np.array(side.arm_end)
            node = mbs.AddNode(ei.NodeRigidBodyRxyz(referenceCoordinates=[*ref, 0, 0, 0]))
            body = mbs.AddObject(ei.ObjectRigidBody(
                physicsMass=1.0, physicsInertia=[0.1, 0.1, 0.1, 0, 0, 0], nodeNumber=node))

            def mk(p, body=body, ref=ref):
                return mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=body,
                                                        localPosition=list(np.array(p) - ref)))

            def mg(p):
                return mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=ground, localPosition=list(p)))

            b = side.bushing
            R = np.array(b.frame).T          # columns: axis, radial 1, radial 2
            K6 = np.diag(b.stiffness6())
            mbs.AddObject(ei.ObjectConnectorRigidBodySpringDamper(
                markerNumbers=[mg(b.centre), mk(b.centre)], stiffness=K6.tolist(),
                damping=np.zeros((6, 6)).tolist(), rotationMarker0=R.tolist(),
                rotationMarker1=R.tolist(), useIntrinsicFormulation=False))
            mbs.AddObject(ei.CartesianSpringDamper(
                markerNumbers=[mg(side.spring_point), mk(side.spring_point)],
                stiffness=[0.0, 0.0, g.spring_rate], damping=[0.0, 0.0, 0.0]))
            dm = mg(side.wheel_centre)
            driver = mbs.AddObject(ei.ObjectJointGeneric(
                markerNumbers=[dm, mk(side.wheel_centre)], constrainedAxes=[0, 0, 1, 0, 0, 0]))
            pm = mbs.AddMarker(ei.MarkerBodyPosition(
                bodyNumber=body, localPosition=list(np.array(side.contact_patch) - ref)))
            sides[side.name] = _SideHandles(body, node, driver, dm, pm)
            side_mk = mk
            sides[side.name].mk = side_mk       # type: ignore[attr-defined]
        self.sides = sides
        if self.kind == "flexible":
            self._attach_flexible()
        else:
            self._attach_lumped()
        self.loads = {}
        for side in g.sides:
            self.loads[side.name] = mbs.AddLoad(ei.LoadForceVector(
                markerNumber=sides[side.name].patch_marker, loadVector=[0.0, 0.0, 0.0]))
        mbs.Assemble()
        s = self.settings = exu.SimulationSettings()
        s.linearSolverType = exu.LinearSolverType.EigenSparse
        s.staticSolver.numberOfLoadSteps = 1
        s.staticSolver.newton.relativeTolerance = 1e-10
        s.staticSolver.newton.absoluteTolerance = 1e-10
        s.staticSolver.verboseMode = 0
        s.displayStatistics = False
        s.displayComputationTime = False
        s.solutionSettings.writeSolutionToFile = False  # (no file output)

    def _fix(self, m0: int, m1: int) -> None:
        import exudyn.itemInterface as ei  # noqa: N813

        self.mbs.AddObject(ei.ObjectJointGeneric(markerNumbers=[m0, m1],
                                                 constrainedAxes=[1, 1, 1, 1, 1, 1]))

    def _attach_flexible(self) -> None:
        import exudyn.itemInterface as ei  # noqa: N813
        from exudyn.FEM import ObjectFFRFreducedOrderInterface

        g = self.geometry
        cb = self.cb
        o = np.asarray(g.beam_origin)
        frame = cb.ref[0]
        cms = ObjectFFRFreducedOrderInterface(_FEMData(cb, frame),
                                              rigidBodyNodeType="NodeType.RotationRxyz")
        cms.massMatrixReduced = cb.M.copy()
        cms.stiffnessMatrixReduced = cb.K.copy()
        cms.massMatrixFFRFreduced[cms.nODE2rigid:, cms.nODE2rigid:] = cb.M
        obj = cms.AddObjectFFRFreducedOrder(self.mbs, positionRef=list(o + frame))
        self._cms = cms
        self._ffrf = obj
        mbs = self.mbs
        # interface 1 = the floating frame (its node), at the low-y reference point
        m1 = mbs.AddMarker(ei.MarkerNodeRigid(nodeNumber=obj["nRigidBody"]))
        self._fix(self.sides[g.right.name].mk(o + frame), m1)
        ring = cb.rings[1]
        w = np.full(len(ring), 1.0 / len(ring))
        m2 = mbs.AddMarker(ei.MarkerSuperElementRigid(
            bodyNumber=obj["oFFRFreducedOrder"], meshNodeNumbers=[int(i) for i in ring],
            weightingFactors=w.tolist()))
        centre = cb.nodes[ring].mean(axis=0)     # the marker sits at the ring's node centroid
        self._fix(self.sides[g.left.name].mk(o + centre), m2)

    def _attach_lumped(self) -> None:
        import exudyn.itemInterface as ei  # noqa: N813

        from twistbeam.mbs.chain import add_lumped_beam

        g = self.geometry
        o = np.asarray(g.beam_origin)
        h = add_lumped_beam(self.mbs, self.beam, origin=tuple(o))
        self._chain = h
        for side, body in ((g.right, h.bodies[0]), (g.left, h.bodies[-1])):
            hp = self.beam.hinges[0 if side.sign < 0 else -1].point
            p = o + np.array([hp[0], side.beam_end_y, hp[2]])
            node_pos = np.array(self.mbs.GetNodeParameter(h.nodes[0 if side.sign < 0 else -1],
                                                          "referenceCoordinates")[:3])
            mb = self.mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=body,
                                                       localPosition=list(p - node_pos)))
            self._fix(self.sides[side.name].mk(p), mb)

    # -- solving ----------------------------------------------------------------------------
    def _solve(self) -> None:
        import exudyn as exu

        ok = self.mbs.SolveStatic(self.settings)
        if not ok:
            raise RuntimeError(f"Exudyn static solve failed ({self.kind} beam)")
        sd = self.mbs.systemData
        sd.SetODE2Coordinates(sd.GetODE2Coordinates(), configuration=exu.ConfigurationType.Initial)
        sd.SetAECoordinates(sd.GetAECoordinates(), configuration=exu.ConfigurationType.Initial)

    def _reset(self) -> None:
        import exudyn as exu

        sd = self.mbs.systemData
        zero = 0 * np.asarray(sd.GetODE2Coordinates(configuration=exu.ConfigurationType.Reference))
        sd.SetODE2Coordinates(zero, configuration=exu.ConfigurationType.Initial)
        sd.SetAECoordinates(0 * np.asarray(sd.GetAECoordinates()),
                            configuration=exu.ConfigurationType.Initial)

    def _set_stroke(self, zl: float, zr: float) -> None:
        for side, z in ((self.geometry.left, zl), (self.geometry.right, zr)):
            p = np.array(side.wheel_centre) + np.array([0.0, 0.0, z])
            self.mbs.SetMarkerParameter(self.sides[side.name].driver_marker, "localPosition",
                                        p.tolist())

    def _wheel(self, side) -> tuple[float, float, float, float]:
        import exudyn as exu

        h = self.sides[side.name]
        A = np.array(self.mbs.GetNodeOutput(h.node, exu.OutputVariableType.RotationMatrix)
                     ).reshape(3, 3)
        toe, cam = toe_camber(A @ np.array([0.0, float(side.sign), 0.0]), side.sign)
        local = np.array(side.wheel_centre) - np.array(side.arm_end)
        x = self.mbs.GetObjectOutputBody(h.body, exu.OutputVariableType.Position,
                                         localPosition=local.tolist())[0] - side.wheel_centre[0]
        # JointGeneric ForceLocal: constraint force in the marker-0 (ground, global) frame; sign
        # checked against the full FE (upward force needed for bump)
        f = np.array(self.mbs.GetObjectOutput(h.driver, exu.OutputVariableType.ForceLocal))
        return toe, cam, x, float(f[2])

    def stroke(self, test: Literal["opposite", "parallel"], s_max: float = 0.040,
               step: float = 0.002) -> StrokeCurves:
        """Opposite or parallel stroke sweep, continuation from design position both ways."""
        t0 = time.perf_counter()
        npos = round(s_max / step)
        sp_ = np.linspace(0.0, s_max, npos + 1)
        sr = -1.0 if test == "opposite" else 1.0
        rows = {}
        for direction in (1.0, -1.0):
            self._reset()
            for s in sp_:
                s = direction * s
                self._set_stroke(s, sr * s)
                self._solve()
                rows[round(s, 9)] = [self._wheel(self.geometry.left),
                                     self._wheel(self.geometry.right)]
        self._set_stroke(0.0, 0.0)
        s = np.array(sorted(rows))
        data = np.array([rows[k] for k in s])
        return StrokeCurves(test=test, model=self.kind, s=s, toe=data[:, :, 0],
                            camber=data[:, :, 1], spindle_x=data[:, :, 2], fz=data[:, :, 3],
                            track=self.geometry.track, wall_time=time.perf_counter() - t0)

    def lateral(self, case: Literal["same", "opposite"] = "same",
                force: float = 1000.0) -> LateralCurves:
        """Lateral force at the contact patches, wheel centres held vertically."""
        t0 = time.perf_counter()
        self._reset()
        self._set_stroke(0.0, 0.0)
        g = self.geometry
        for side in g.sides:
            fy = force if (case == "same" or side.sign > 0) else -force
            self.mbs.SetLoadParameter(self.loads[side.name], "loadVector", [0.0, fy, 0.0])
        self._solve()
        toe = np.zeros(2)
        cam = np.zeros(2)
        for i, side in enumerate((g.left, g.right)):
            toe[i], cam[i], _, _ = self._wheel(side)
        for side in g.sides:
            self.mbs.SetLoadParameter(self.loads[side.name], "loadVector", [0.0, 0.0, 0.0])
        self._reset()
        return LateralCurves(case=case, model=self.kind, force=force, toe_per_N=toe / force,
                             camber_per_N=cam / force, wall_time=time.perf_counter() - t0)

"""Full nonlinear FE of the twist-beam suspension in OpenSees (the validation "truth").

The axle of `SuspensionGeometry`: per side, the trailing arm, spindle and beam-end weld form one
rigid body, modelled as a star of very stiff corotational elastic beams (exact under large
rotation, unlike OpenSees `rigidLink`, DESIGN.md section 7) from the spindle mount to the pivot,
the wheel centre, the spring seat, the beam end and the contact patch. The beam between the
arms is either
  - 'shell': the corotational ASDShellQ4 shell model of `twistbeam.fe` (the same model as the
    virtual tests), its end rings tied to reference nodes that join the arm stars, or
  - 'beam_elements': a chain of corotational elasticBeamColumn elements with the section's
    EA, EI (principal axes), GJ on the shear-centre (or centroid) axis -- the "beam-element FE",
    a second reference with the same suspension but beam-theory physics (no Wagner stiffening).
Pivot bushings are zeroLength elements from a fixed ground node with six uncoupled springs in
the bushing frame (-orient axis, radial 1). zeroLength's frame is fixed in space (set from the
initial geometry, never rotated) and its deformation is the plain difference of the two nodes'
displacement and rotation DOFs; with one node on the ground this is the bushing frame attached to
the body side, and the arm's rotation about the bushing axis (up to ~5 deg at 40 mm stroke)
enters the torsion spring as an angle, the conical/radial parts stay small (see
docs/validation.md). Coil springs: zeroLength, vertical (global z) only, between a ground node
and the arm seat: a long vertical coil whose line of action does not tilt.
Wheel-centre strokes are prescribed on the vertical DOF only (x, y and rotations free); the
vertical reaction is the wheel-centre force. Toe and camber come from the spindle's spin axis,
the current vector from the spindle mount to the wheel centre (both nodes of the rigid star), so
they are exact under large rotation and use the definitions of `twistbeam.reference.curves`.

OpenSees has one global model per process: every test wipes and rebuilds it.
"""

from __future__ import annotations

import itertools
import time
from dataclasses import asdict, dataclass, field
from typing import Literal

import numpy as np

from twistbeam.design import Design
from twistbeam.mesh import MeshSettings
from twistbeam.reference.curves import LateralCurves, StrokeCurves, toe_camber
from twistbeam.reference.geometry import SuspensionGeometry, baseline_geometry
from twistbeam.section import STEEL, Material, Section


class FullFEError(RuntimeError):
    """The full-suspension FE did not converge; names the test and the load level reached."""


@dataclass(frozen=True)
class FullFESettings:
    """Settings of the full-suspension FE.

    beam: 'shell' (twistbeam.fe shell model) or 'beam_elements' (elasticBeamColumn chain).
    mesh: shell mesh (beam='shell'). n_elements: beam elements along the beam.
    axis: line of the beam elements, 'shear_centre' or 'centroid'.
    substeps: load steps per output grid point; max_cuts: step halvings before giving up.
    tol: Newton tolerance on the displacement increment norm [m / rad].
    rigid_factor: E of the rigid-body spokes relative to steel (a rigidity check: x10 must not
        change the responses).
    """

    beam: Literal["shell", "beam_elements"] = "shell"
    mesh: MeshSettings = field(default_factory=MeshSettings)
    n_elements: int = 48
    axis: Literal["shear_centre", "centroid"] = "shear_centre"
    substeps: int = 1
    max_cuts: int = 6
    tol: float = 1e-9
    max_iter: int = 30
    rigid_factor: float = 1e4

    def __post_init__(self) -> None:
        if self.beam not in ("shell", "beam_elements"):
            raise ValueError(f"beam = {self.beam!r}: rule 'shell or beam_elements'")
        if self.n_elements < 2:
            raise ValueError(f"n_elements = {self.n_elements}: rule 'n_elements >= 2'")
        if self.substeps < 1:
            raise ValueError(f"substeps = {self.substeps}: rule 'substeps >= 1'")

    def as_dict(self) -> dict:
        d = asdict(self)
        d["mesh"] = asdict(self.mesh)
        return d


class _Tags:
    """Consecutive OpenSees tags per kind."""

    def __init__(self) -> None:
        self._n: dict[str, int] = {}

    def __call__(self, kind: str) -> int:
        self._n[kind] = self._n.get(kind, 0) + 1
        return self._n[kind]


def _perp(axis: np.ndarray) -> list[float]:
    """A vecxz for geomTransf: global z unless the element is nearly vertical."""
    a = axis / np.linalg.norm(axis)
    return [1.0, 0.0, 0.0] if abs(a[2]) > 0.9 else [0.0, 0.0, 1.0]


class FullSuspensionFE:
    """Builder and K&C tests of the full-suspension FE for one beam design.

    Units SI. Each public test method builds a fresh OpenSees model, runs, and returns curves.
    """

    def __init__(self, design: Design, geometry: SuspensionGeometry | None = None,
                 settings: FullFESettings | None = None, material: Material = STEEL) -> None:
        self.design = design
        self.geometry = geometry or baseline_geometry()
        self.settings = settings or FullFESettings()
        self.material = material
        self.section = Section(design, material=material)

    # -- model ------------------------------------------------------------------------------
    def _node(self, p) -> int:
        import openseespy.opensees as ops

        t = self._t("node")
        ops.node(t, *map(float, p))
        return t

    def _elastic(self, i: int, j: int, A: float, E: float, G: float, J: float, Iy: float,
                 Iz: float, vecxz=None) -> int:
        import openseespy.opensees as ops

        pi = np.array(ops.nodeCoord(i))
        pj = np.array(ops.nodeCoord(j))
        tt = self._t("transf")
        ops.geomTransf("Corotational", tt, *(vecxz if vecxz is not None else _perp(pj - pi)))
        e = self._t("ele")
        ops.element("elasticBeamColumn", e, i, j, A, E, G, J, Iy, Iz, tt)
        return e

    def _spoke(self, i: int, j: int) -> int:
        """A rigid-body spoke: 40 mm solid bar of rigid_factor x steel."""
        E = self.material.E * self.settings.rigid_factor
        r = 0.02
        A = np.pi * r**2
        Ib = np.pi * r**4 / 4
        return self._elastic(i, j, A, E, E / 2.6, 2 * Ib, Ib, Ib)

    def build(self) -> dict:
        """Build the model in OpenSees' global domain; returns the node map per side."""
        import openseespy.opensees as ops

        ops.wipe()
        ops.model("basic", "-ndm", 3, "-ndf", 6)
        self._t = _Tags()
        g = self.geometry
        ends = self._build_beam()           # (right end node, left end node)
        nodes = {}
        for side, end in zip((g.right, g.left), ends, strict=True):
            n = {k: self._node(getattr(side, k)) for k in
                 ("arm_end", "pivot", "wheel_centre", "spring_point", "contact_patch")}
            n["beam_end"] = end
            for k in ("pivot", "wheel_centre", "spring_point", "beam_end"):
                self._spoke(n["arm_end"], n[k])
            self._spoke(n["wheel_centre"], n["contact_patch"])
            # bushing: ground node at the centre, six springs in the bushing frame
            b = side.bushing
            gb = self._node(b.centre)
            ops.fix(gb, 1, 1, 1, 1, 1, 1)
            mats = []
            for kval in b.stiffness6():
                m = self._t("mat")
                ops.uniaxialMaterial("Elastic", m, float(kval))
                mats.append(m)
            ops.element("zeroLength", self._t("ele"), gb, n["pivot"], "-mat", *mats,
                        "-dir", 1, 2, 3, 4, 5, 6, "-orient", *b.frame[0], *b.frame[1])
            # coil spring: vertical only
            gs = self._node(side.spring_point)
            ops.fix(gs, 1, 1, 1, 1, 1, 1)
            m = self._t("mat")
            ops.uniaxialMaterial("Elastic", m, float(g.spring_rate))
            ops.element("zeroLength", self._t("ele"), gs, n["spring_point"], "-mat", m,
                        "-dir", 3)
            nodes[side.name] = n
        self.nodes = nodes
        return nodes

    def _beam_axis_point(self, y: float) -> np.ndarray:
        p = self.section.properties
        ax, az = p.shear_centre if self.settings.axis == "shear_centre" else p.centroid
        o = self.geometry.beam_origin
        return np.array([o[0] + ax, o[1] + y, o[2] + az])

    def _build_beam(self) -> tuple[int, int]:
        if self.settings.beam == "beam_elements":
            return self._build_beam_elements()
        return self._build_shell_beam()

    def _build_beam_elements(self) -> tuple[int, int]:
        """Corotational elasticBeamColumn chain; principal axes of (Ix, Iz, Ixz)."""
        p = self.section.properties
        mat = self.material
        L = self.geometry.beam_length
        # principal second moments in the section plane (x fwd, z up); angle of axis 1 from x
        Ixx, Izz, Ixz = p.Ix, p.Iz, p.Ixz   # Ix = int z^2 (bending about x), Iz = int x^2
        phi = 0.5 * np.arctan2(-2 * Ixz, Ixx - Izz)
        c, s = np.cos(phi), np.sin(phi)
        I_about_1 = Ixx * c**2 + Izz * s**2 - 2 * Ixz * s * c   # about axis (c, 0, s)
        I_about_2 = Ixx * s**2 + Izz * c**2 + 2 * Ixz * s * c   # about axis (-s, 0, c)
        # local x = +y (global); vecxz = axis 2 direction -> local z = axis 2, local y = axis 1
        # check: local y = z cross x = (-s,0,c) x (0,1,0) = (-c, 0, -s) (= -axis 1, fine)
        vecxz = [-s, 0.0, c]
        ys = np.linspace(-0.5 * L, 0.5 * L, self.settings.n_elements + 1)
        ids = [self._node(self._beam_axis_point(y)) for y in ys]
        for i, j in itertools.pairwise(ids):
            self._elastic(i, j, p.area, mat.E, mat.G, p.J, Iy=I_about_1, Iz=I_about_2,
                          vecxz=vecxz)
        return ids[0], ids[-1]

    def _build_shell_beam(self) -> tuple[int, int]:
        from twistbeam.reference import shellbeam

        return shellbeam.build_shell_beam(self)

    # -- analysis ---------------------------------------------------------------------------
    def _analysis(self, dlam: float) -> None:
        import openseespy.opensees as ops

        ops.wipeAnalysis()
        # sp constraints with non-zero values need Transformation (Plain assumes zero);
        # there are no MP constraints, so its partly-fixed-master problem does not arise
        ops.constraints("Transformation")
        ops.numberer("RCM")
        ops.system("UmfPack")
        ops.test("NormDispIncr", self.settings.tol, self.settings.max_iter, 0)
        ops.algorithm("Newton")
        ops.integrator("LoadControl", dlam)
        ops.analysis("Static")

    def _advance(self, dlam: float, what: str, lam0: float) -> None:
        """Advance the load factor by dlam with step cutting."""
        import openseespy.opensees as ops

        done = 0.0
        step = dlam
        cuts = 0
        while done < dlam * (1 - 1e-12):
            step = min(step, dlam - done)
            ops.integrator("LoadControl", step)
            if ops.analyze(1) == 0:
                done += step
                continue
            cuts += 1
            if cuts > self.settings.max_cuts:
                raise FullFEError(f"full-suspension FE, {what}: no convergence at load factor "
                                  f"{lam0 + done:.4g} after {cuts - 1} step cuts "
                                  f"(design {self.design.as_mm()} mm)")
            step *= 0.5

    def _pos(self, n: int) -> np.ndarray:
        import openseespy.opensees as ops

        return np.array(ops.nodeCoord(n)) + np.array(ops.nodeDisp(n)[:3])

    def _wheel_state(self, side) -> tuple[float, float, float]:
        n = self.nodes[side.name]
        axis = self._pos(n["wheel_centre"]) - self._pos(n["arm_end"])
        toe, cam = toe_camber(axis, side.sign)
        x = self._pos(n["wheel_centre"])[0] - side.wheel_centre[0]
        return toe, cam, x

    def _stroke_branch(self, s_target: np.ndarray, signs: tuple[int, int], what: str):
        """Solve from design position to the strokes s_target (monotone, from 0).

        signs: stroke sign of (left, right) relative to s. Returns arrays per point.
        """
        import openseespy.opensees as ops

        g = self.geometry
        self.build()
        s_end = float(s_target[-1])
        ops.timeSeries("Linear", 1)
        ops.pattern("Plain", 1, 1)
        for side, sg in zip((g.left, g.right), signs, strict=True):
            ops.sp(self.nodes[side.name]["wheel_centre"], 3, sg * s_end)
        self._analysis(1.0)
        out = []
        lam = 0.0
        for s in s_target:
            target = float(s / s_end) if s_end != 0 else 0.0
            if target > lam:
                sub = (target - lam) / self.settings.substeps
                for _ in range(self.settings.substeps):
                    self._advance(sub, what, lam)
                    lam += sub
            ops.reactions()
            row = []
            for side in (g.left, g.right):
                toe, cam, x = self._wheel_state(side)
                # nodeReaction is the support reaction on the structure = driver force
                fz = ops.nodeReaction(self.nodes[side.name]["wheel_centre"], 3)
                row.append((toe, cam, x, fz))
            out.append(row)
        return np.array(out)      # (P, 2, 4)

    def stroke(self, test: Literal["opposite", "parallel"], s_max: float = 0.040,
               step: float = 0.002) -> StrokeCurves:
        """Opposite (left +s, right -s) or parallel (both +s) stroke over [-s_max, s_max]."""
        if test not in ("opposite", "parallel"):
            raise ValueError(f"test = {test!r}: rule 'opposite or parallel'")
        if not (0 < step <= s_max):
            raise ValueError(f"step = {step}: rule '0 < step <= s_max = {s_max}'")
        t0 = time.perf_counter()
        npos = round(s_max / step)
        sp = np.linspace(0.0, s_max, npos + 1)
        signs = (1, -1) if test == "opposite" else (1, 1)
        up = self._stroke_branch(sp, signs, f"{test} stroke to +{s_max * 1e3:g} mm")
        down = self._stroke_branch(-sp, signs, f"{test} stroke to -{s_max * 1e3:g} mm")
        s = np.concatenate([-sp[::-1], sp[1:]])
        data = np.concatenate([down[::-1], up[1:]])
        return StrokeCurves(
            test=test, model="full_fe" if self.settings.beam == "shell" else "beam_fe", s=s,
            toe=data[:, :, 0], camber=data[:, :, 1], spindle_x=data[:, :, 2], fz=data[:, :, 3],
            track=self.geometry.track, wall_time=time.perf_counter() - t0,
            info={"settings": self.settings.as_dict(), "design_mm": self.design.as_mm()})

    def lateral(self, case: Literal["same", "opposite"] = "same",
                force: float = 1000.0) -> LateralCurves:
        """Lateral force at the contact patches, wheel centres held vertically (linear range:
        one load step, the response per newton)."""
        import openseespy.opensees as ops

        if case not in ("same", "opposite"):
            raise ValueError(f"case = {case!r}: rule 'same or opposite'")
        t0 = time.perf_counter()
        g = self.geometry
        self.build()
        for side in g.sides:
            ops.fix(self.nodes[side.name]["wheel_centre"], 0, 0, 1, 0, 0, 0)
        ops.timeSeries("Linear", 1)
        ops.pattern("Plain", 1, 1)
        for side in g.sides:
            fy = force if (case == "same" or side.sign > 0) else -force
            ops.load(self.nodes[side.name]["contact_patch"], 0.0, fy, 0.0, 0.0, 0.0, 0.0)
        self._analysis(1.0)
        self._advance(1.0, f"lateral force ({case})", 0.0)
        toe = np.zeros(2)
        cam = np.zeros(2)
        for i, side in enumerate((g.left, g.right)):
            toe[i], cam[i], _ = self._wheel_state(side)
        return LateralCurves(case=case, model="full_fe" if self.settings.beam == "shell"
                             else "beam_fe", force=force, toe_per_N=toe / force,
                             camber_per_N=cam / force, wall_time=time.perf_counter() - t0)

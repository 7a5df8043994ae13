"""The five virtual tests (docs/conventions.md §5) and the load-stepping driver.

- 'twist': whole beam; the low-y reference node is fixed in all six DOFs, the high-y one turns
  about y under displacement control (DisplacementControl on its ry DOF with a unit reference
  moment, so the load factor *is* the twisting moment [N m]) to +-twist_deg; its other DOFs
  follow `FESettings.end_condition`. Fixing the low end's twist is the same as applying equal
  and opposite moments at the two ends: the support's moment reaction is the opposite moment.
- 'bend_fx', 'bend_fz', 'bend_mx', 'bend_mz': half beam y = 0 .. L/2; the y = 0 ring is
  clamped (all six DOFs of its nodes), the y = L/2 ring is tied to its shear-centre reference
  node, which carries +bend_force along x or z, or +bend_moment about x or z, ramped by load
  control in bend_steps equal steps.

Newton with automatic step cutting: a failed step is halved (up to max_cuts consecutive
times, and never below 1/2^max_cuts of the nominal step) and grows back after a success.
If a step still fails, `FEConvergenceError` names the test, the load level reached and the
design, and carries the partial result (every converged step, flagged
`info['partial'] = True`), which `run_virtual_tests` saves next to the cache.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import openseespy.opensees as ops

from twistbeam import __version__
from twistbeam.codehash import fingerprint
from twistbeam.design import BeamTemplate, Design
from twistbeam.errors import InputError, SolverError
from twistbeam.fe.model import FEModel, build_model
from twistbeam.fe.results import TEST_NAMES, TestName, VirtualTestResult, design_mm
from twistbeam.fe.settings import FESettings
from twistbeam.fe.stress import section_forces
from twistbeam.mesh import BeamMesh
from twistbeam.section import STEEL, Material, Section
from twistbeam.sections.base import FamilySection
from twistbeam.sections.open_v import OpenV

# Unit load direction of each bending case at the tip reference node (Fx Fy Fz Mx My Mz).
BEND_DIRECTION: dict[str, tuple[int, ...]] = {
    "bend_fx": (1, 0, 0, 0, 0, 0),
    "bend_fz": (0, 0, 1, 0, 0, 0),
    "bend_mx": (0, 0, 0, 1, 0, 0),
    "bend_mz": (0, 0, 0, 0, 0, 1),
}

# Fixed DOFs (1 = fixed) of the high-y reference node in the twist test, ry controlled.
TWIST_END_FIXITY: dict[str, tuple[int, ...]] = {
    "floating": (0, 0, 0, 0, 0, 0),
    "axially_free": (1, 0, 1, 1, 0, 1),
    "axially_fixed": (1, 1, 1, 1, 0, 1),
}


class FEConvergenceError(SolverError):
    """A virtual test did not converge even after step cutting.

    test, design (mm), level_reached and target (load-control: fraction of the full load;
    twist: end rotation [rad]); partial: the converged part as a VirtualTestResult (flagged
    info['partial'] = True); partial_path: where it was saved (set by run_virtual_tests).
    """

    def __init__(self, test: str, design: dict, level_reached: float, target: float,
                 unit: str, partial: VirtualTestResult | None, detail: str = "") -> None:
        self.test = test
        self.design = design
        self.level_reached = level_reached
        self.target = target
        self.unit = unit
        self.partial = partial
        self.detail = detail
        self.partial_path: Path | None = None
        dstr = ", ".join(f"{k} {v:g} mm" for k, v in design.items())
        super().__init__(
            f"FE test '{test}' did not converge: reached {level_reached:.6g} of {target:.6g} "
            f"{unit} for design ({dstr}){'; ' + detail if detail else ''}")

    def __str__(self) -> str:
        text = super().__str__()
        if self.partial_path is not None:
            text += f" (partial result saved to {self.partial_path})"
        return text


def code_version() -> str:
    """twistbeam version + fingerprint of the modules the virtual tests import and of the
    shipped data (`twistbeam.codehash`; plots and reports are not imported by them, so
    editing those keeps the cache)."""
    return f"{__version__}+{fingerprint('twistbeam.fe.virtual_tests', length=10)}"


class _Recorder:
    """Collects the measurements of every converged state."""

    def __init__(self, model: FEModel, keep_nodes: bool = True) -> None:
        self.model = model
        self.keep_nodes = keep_nodes
        self.rows: list[dict[str, np.ndarray]] = []

    def record(self, load: float, applied: np.ndarray) -> None:
        m = self.model
        u = m.displacements()
        ks = m.mesh.stations
        rot = np.zeros((len(ks), 3))
        tr = np.zeros((len(ks), 3))
        res = np.zeros(len(ks))
        fint = np.zeros((len(ks), 3))
        mint = np.zeros((len(ks), 3))
        for i, k in enumerate(ks):
            fit = m.ring_fit(int(k), u)
            rot[i], tr[i], res[i] = fit.rotvec, fit.translation, fit.residual
            fint[i], mint[i] = m.cut_resultant(int(k), u, fit)
        disp, reac = m.ref_state()
        reac = np.where(np.isnan(reac), reac, reac + applied)
        row: dict[str, np.ndarray] = dict(
            load=np.asarray(load, dtype=float), rotation=rot, translation=tr, fit_residual=res,
            internal_force=fint, internal_moment=mint, ref_displacement=disp, ref_reaction=reac)
        if self.keep_nodes:
            row["node_displacement"] = u
        row["shell_forces"] = section_forces(m.n_shells)
        self.rows.append(row)

    def stacked(self) -> dict[str, np.ndarray]:
        return {k: np.array([r[k] for r in self.rows]) for k in self.rows[0]}


def _analysis(settings: FESettings) -> None:
    ops.constraints("Plain")
    ops.numberer("RCM")
    ops.system("UmfPack")
    ops.test("EnergyIncr", settings.tol, settings.max_iter, 0)
    ops.algorithm("Newton")
    ops.integrator("LoadControl", 0.0)  # replaced by the driver before each step
    ops.analysis("Static")


def _drive(levels: list[float], current: Callable[[], float],
           set_increment: Callable[[float], None], on_converged: Callable[[], None],
           settings: FESettings) -> dict:
    """Advance through the target `levels` (monotonic from the current level).

    Returns statistics: steps attempted, converged, cuts, Newton failures. Raises
    _StepFailedError(level reached) when a step fails after max_cuts halvings.
    """
    stats = {"attempts": 0, "converged": 0, "cuts": 0}
    for target in levels:
        nominal = target - current()
        step = nominal
        cuts_here = 0  # consecutive failures
        while abs(target - current()) > 1e-12 * max(1.0, abs(target)):
            remaining = target - current()
            if abs(step) > abs(remaining):
                step = remaining
            set_increment(step)
            stats["attempts"] += 1
            ok = ops.analyze(1)
            if ok == 0:
                stats["converged"] += 1
                on_converged()
                cuts_here = 0
                step = 2.0 * step if abs(2.0 * step) <= abs(nominal) else nominal  # grow back
            else:
                cuts_here += 1
                stats["cuts"] += 1
                # give up after max_cuts consecutive halvings, or once the step has shrunk
                # below nominal / 2^max_cuts (no creeping towards the target in ever
                # smaller steps)
                if cuts_here > settings.max_cuts or (
                        abs(step) * 0.5 < abs(nominal) * 0.5**settings.max_cuts * (1 - 1e-9)):
                    raise _StepFailedError(current(), target, stats)
                step *= 0.5
    return stats


class _StepFailedError(Exception):
    def __init__(self, reached: float, target: float, stats: dict) -> None:
        super().__init__(reached)
        self.reached = reached
        self.target = target
        self.stats = stats


def _label(design: Design | None, section: Section | FamilySection) -> dict:
    """What an error names the section by: the V's design in mm, else the family's key."""
    if design is not None:
        return design_mm(design)
    assert isinstance(section, FamilySection)
    return {k: v for k, v in section.key().items() if isinstance(v, int | float)}


def _result(test: TestName, design: Design | None, settings: FESettings, linear: bool,
            mesh: BeamMesh, rec: _Recorder, t0: float, info: dict) -> VirtualTestResult:
    data = rec.stacked()
    info = {**info, "beam": mesh.section.template.key()}
    if isinstance(mesh.section, FamilySection):  # a non-V family: the result has no Design
        info["family"] = mesh.section.key()
    mat = mesh.section.material
    if mat != STEEL:  # a V of another material: said in the result (the design does not)
        info["material"] = {"E": mat.E, "nu": mat.nu, "rho": mat.rho}
    return VirtualTestResult(
        test=test, design=design, settings=settings, code_version=code_version(),
        linear=linear, stations=mesh.stations.copy(), station_y=mesh.station_y(mesh.stations),
        wall_time=time.perf_counter() - t0, info=info, **data)


def run_test(design: Design, test: TestName, settings: FESettings, linear: bool = False,
             *, template: BeamTemplate | None = None,
             first_step_factor: float = 1.0,
             material: Material | None = None) -> VirtualTestResult:
    """Solve one virtual test in this process (wipes OpenSees' global model).

    template: the beam geometry (length, included angle; default `BeamTemplate()`, the baseline
    car's 1.2 m beam); the mesh spans that length. first_step_factor multiplies the first step
    (> 1 forces a too-large first step; used to exercise step cutting in the tests).
    material: the shell's E, nu and density (default `twistbeam.section.STEEL`). The result
    does not record it: results of another material are not for the FE cache, whose key
    has no material (`run_section_test` of an `OpenV` of another material comes here).
    """
    if test not in TEST_NAMES:
        raise InputError(f"test = {test!r}: rule 'one of {', '.join(TEST_NAMES)}'")
    t0 = time.perf_counter()
    section = Section(design, template or BeamTemplate(), material or STEEL)
    ms = settings.mesh.to_mesh_settings()
    if test == "twist":
        return _run_twist(design, section, ms, settings, linear, t0, first_step_factor)
    return _run_bending(design, section, ms, test, settings, linear, t0, first_step_factor)


def run_section_test(section: FamilySection, test: TestName, settings: FESettings,
                     linear: bool = False) -> VirtualTestResult:
    """Solve one virtual test of a section of any family (`twistbeam.sections`) on its own
    beam template. The open V runs as `run_test` (the same model, numbers and `design`);
    another family's result has design None and the family's key in info['family']. The
    mesh's `across` elements are shared among the family's pieces; a closed section's ring
    wraps round; the tests' supports and loads are the V's (module docstring)."""
    if isinstance(section, OpenV):
        return run_test(section.design, test, settings, linear, template=section.template,
                        material=section.material)
    if test not in TEST_NAMES:
        raise InputError(f"test = {test!r}: rule 'one of {', '.join(TEST_NAMES)}'")
    t0 = time.perf_counter()
    ms = settings.mesh.to_mesh_settings()
    if test == "twist":
        return _run_twist(None, section, ms, settings, linear, t0, 1.0)
    return _run_bending(None, section, ms, test, settings, linear, t0, 1.0)


def _levels(n: int, end: float, first_factor: float) -> list[float]:
    lv = [end * (i + 1) / n for i in range(n)]
    if first_factor != 1.0:
        lv = [min(first_factor * lv[0], end) if end > 0 else max(first_factor * lv[0], end)] + [
            v for v in lv if abs(v) > abs(first_factor * lv[0])]
    return lv


def _run_twist(design: Design | None, section: Section | FamilySection, ms,
               settings: FESettings, linear: bool, t0: float,
               first_factor: float) -> VirtualTestResult:
    mesh = BeamMesh(section, ms)
    theta = np.radians(settings.twist_deg)
    # mirror-symmetric model: symmetric V and symmetric mesh across it (other families: the
    # mirror map below is the V's, so they solve both signs under 'auto')
    symmetric = (design is not None and abs(design.L_upper - design.L_lower) < 1e-12
                 and ms.across_lower == ms.across_upper)
    both = settings.twist_signs == "both" or (settings.twist_signs == "auto" and not symmetric)
    signs = (1.0, -1.0) if both else (1.0,)
    branches = []
    info: dict = {"end_condition": settings.end_condition, "n_elements": len(mesh.quads),
                  "load_unit": "N m (moment about y at the high-y reference node)",
                  "order": "load ascending; the unloaded state is at info['zero_index']",
                  "stats": {}}
    for sgn in signs:
        levels = _levels(settings.twist_steps, sgn * theta, first_factor)
        # 'restart': every level solved from the unloaded state in one step (elastic, so
        # path independent); 'continuation': one ramp through all levels.
        runs = ([[lv] for lv in levels] if settings.twist_path == "restart" and not linear
                else [levels])
        rec: _Recorder | None = None
        stats = {"attempts": 0, "converged": 0, "cuts": 0}
        for run_levels in runs:
            model = build_model(mesh, linear=linear, tie_low=True, tie_high=True,
                                tie_stiffness=settings.tie_stiffness)
            a, b = model.ref_tags
            ops.fix(a, 1, 1, 1, 1, 1, 1)
            ops.fix(b, *TWIST_END_FIXITY[settings.end_condition])
            ops.timeSeries("Linear", 1)
            ops.pattern("Plain", 1, 1)
            ops.load(b, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0)  # unit moment: load factor = moment
            _analysis(settings)
            info["n_dof"] = model.n_dof()
            if rec is None:
                rec = _Recorder(model)
                rec.record(0.0, np.zeros((2, 6)))
            rec.model = model
            final_only = settings.twist_path == "restart" and not linear

            def record(rec=rec) -> None:
                lam = ops.getLoadFactor(1)
                rec.record(lam, np.vstack([np.zeros(6), [0.0, 0.0, 0.0, 0.0, lam, 0.0]]))

            def on_conv(record=record, final_only=final_only) -> None:
                if not final_only:  # restart mode records the requested level only (below)
                    record()

            def current(b=b) -> float:
                return float(ops.nodeDisp(b, 5))

            def set_incr(d: float, b=b) -> None:
                ops.integrator("DisplacementControl", b, 5, d)

            try:
                st = _drive(run_levels, current, set_incr, on_conv, settings)
            except _StepFailedError as e:
                branches.append(rec)
                res = _merge_twist(design, settings, linear, mesh, branches, t0, info)
                res.info["partial"] = True
                raise FEConvergenceError("twist" + ("-linear" if linear else ""),
                                         _label(design, section), np.degrees(e.reached),
                                         np.degrees(e.target), "deg twist", res,
                                         f"{e.stats['cuts']} step cuts") from None
            if final_only:
                record()
            for k in stats:
                stats[k] += st[k]
        info["stats"]["+" if sgn > 0 else "-"] = stats
        assert rec is not None  # runs is never empty
        branches.append(rec)
    if settings.twist_signs == "auto" and symmetric:
        branches.append(_mirrored(branches[0], mesh))
        info["negative_branch"] = "mirror image z -> -z of the positive one (symmetric section)"
    return _merge_twist(design, settings, linear, mesh, branches, t0, info)


# Reflection z -> -z: polar vectors (positions, forces) flip z; pseudovectors (rotations,
# moments) flip x and y.
_POLAR = np.array([1.0, 1.0, -1.0])
_AXIAL = np.array([-1.0, -1.0, 1.0])
# Section forces (N11 N22 N12 M11 M22 M12 Q13 Q23, local axis 1 = y) of the mirrored shell:
# the mirrored shell's axis 2 runs the other way round the section (its nodes are numbered in
# the same j order), which flips the shear terms N12, M12 and Q23 ... (checked against a
# solved negative branch in tests/test_stress.py)
_SHELL_MIRROR = np.array([1.0, 1.0, -1.0, 1.0, 1.0, -1.0, 1.0, -1.0])


def _mirrored(rec: _Recorder, mesh: BeamMesh) -> _Recorder:
    """The twist branch of the opposite sign, by the mirror symmetry of a section with
    L_upper == L_lower about its x axis (exact for the continuum and for the structured mesh,
    whose midline nodes are symmetric: node j of a row mirrors node n_across - 1 - j)."""
    na = mesh.n_across_nodes
    perm = (np.arange(len(mesh.nodes)) // na) * na + (na - 1 - np.arange(len(mesh.nodes)) % na)
    six = np.concatenate([_POLAR, _AXIAL])
    ne = na - 1  # shells per row: shell j of a row mirrors shell na - 2 - j
    eperm = (np.arange(len(mesh.quads)) // ne) * ne + (ne - 1 - np.arange(len(mesh.quads)) % ne)
    out = _Recorder(rec.model, rec.keep_nodes)
    for r in rec.rows:
        m = dict(load=-r["load"], rotation=r["rotation"] * _AXIAL,
                 translation=r["translation"] * _POLAR, fit_residual=r["fit_residual"].copy(),
                 internal_force=r["internal_force"] * _POLAR,
                 internal_moment=r["internal_moment"] * _AXIAL,
                 ref_displacement=r["ref_displacement"] * six,
                 ref_reaction=r["ref_reaction"] * six)
        if "node_displacement" in r:
            m["node_displacement"] = r["node_displacement"][perm] * six
        if "shell_forces" in r:
            m["shell_forces"] = r["shell_forces"][eperm] * _SHELL_MIRROR
        out.rows.append(m)
    return out


def _merge_twist(design, settings, linear, mesh, branches, t0, info) -> VirtualTestResult:
    """One result with both branches, ordered by load (moment) ascending."""
    rec = _Recorder(branches[0].model)
    rows = list(branches[0].rows)
    for br in branches[1:]:
        rows += br.rows[1:]  # drop the duplicate unloaded state
    rows.sort(key=lambda r: float(r["load"]))
    rec.rows = rows
    info = dict(info)
    info["zero_index"] = int(next(i for i, r in enumerate(rows) if float(r["load"]) == 0.0
                                  and np.allclose(r["rotation"], 0.0)))
    return _result("twist", design, settings, linear, mesh, rec, t0, info)


def _run_bending(design: Design | None, section: Section | FamilySection, ms, test: TestName,
                 settings: FESettings, linear: bool, t0: float,
                 first_factor: float) -> VirtualTestResult:
    mesh = BeamMesh.half(section, ms)
    model = build_model(mesh, linear=linear, tie_low=False, tie_high=True,
                        tie_stiffness=settings.tie_stiffness)
    for i in mesh.end_first:
        ops.fix(int(i) + 1, 1, 1, 1, 1, 1, 1)
    b = model.ref_tags[1]
    direction = np.array(BEND_DIRECTION[test], dtype=float)
    magnitude = settings.bend_force if test in ("bend_fx", "bend_fz") else settings.bend_moment
    full = direction * magnitude
    ops.timeSeries("Linear", 1)
    ops.pattern("Plain", 1, 1)
    ops.load(b, *full.tolist())
    _analysis(settings)
    info = {"n_elements": len(mesh.quads), "n_dof": model.n_dof(),
            "load_unit": "N" if test in ("bend_fx", "bend_fz") else "N m",
            "load_direction": direction.tolist(), "zero_index": 0}
    rec = _Recorder(model)
    rec.record(0.0, np.zeros((2, 6)))

    def on_conv() -> None:
        lam = ops.getLoadFactor(1)
        rec.record(lam * magnitude, np.vstack([np.zeros(6), lam * full]))

    def set_incr(d: float) -> None:
        ops.integrator("LoadControl", d)

    def current() -> float:
        return float(ops.getLoadFactor(1))

    try:
        info["stats"] = _drive(_levels(settings.bend_steps, 1.0, first_factor), current, set_incr,
                               on_conv, settings)
    except _StepFailedError as e:
        res = _result(test, design, settings, linear, mesh, rec, t0, info)
        res.info["partial"] = True
        raise FEConvergenceError(test + ("-linear" if linear else ""), _label(design, section),
                                 e.reached * magnitude, magnitude, info["load_unit"], res,
                                 f"{e.stats['cuts']} step cuts") from None
    return _result(test, design, settings, linear, mesh, rec, t0, info)

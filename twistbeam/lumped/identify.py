"""Identification of the lumped-compliance linkage model from the FE virtual tests.

`build_lumped_beam` (pure): virtual-test results -> `LumpedBeam`:
- links: `link_mass_properties` (exact sums over the shell mesh);
- hinge points at the shear centre (default) or the centroid of the hinge section;
- twist spring per hinge from the twist test (hinge angle per `hinges`, hinge moment = the
  applied end moment): the Eq. 1 fit and the PCHIP table are both built; `twist_form` picks
  the one stored as `Hinge.twist`, the other is kept as `Hinge.twist_alternative`;
- kx, kz per hinge from the bending tests: force-case and moment-case stiffness
  (least-squares slope through the origin of hinge moment vs hinge angle) and their average
  (paper Figure 8), mirrored onto the lower half of the beam.
`identify`: runs (or takes from the FE cache) the virtual tests, then `build_lumped_beam`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

import twistbeam
from twistbeam.design import BeamTemplate, Design
from twistbeam.errors import InputError, InternalError
from twistbeam.fe.results import TestName, VirtualTestResult
from twistbeam.fe.runner import run_virtual_tests
from twistbeam.fe.settings import FESettings, MeshSpec
from twistbeam.lumped.beam import Hinge, LumpedBeam
from twistbeam.lumped.chain_statics import bending_tip, twist_end
from twistbeam.lumped.hinge_loads import (
    BENDING_TESTS,
    hinge_curves,
    loaded_steps,
    n_links_of,
    secant_fit,
)
from twistbeam.lumped.hinges import end_to_end, hinge_spans
from twistbeam.lumped.mass import link_mass_properties
from twistbeam.lumped.provenance import IDENTIFIED, SYNTHETIC, Identification, Provenance
from twistbeam.lumped.settings import IdentifySettings, MomentAt, MomentSource
from twistbeam.lumped.shear import shear_stiffness
from twistbeam.lumped.stress import identify_stress
from twistbeam.lumped.synthetic import SYNTHETIC_CODE_VERSION
from twistbeam.lumped.theory import links_from_geometry
from twistbeam.lumped.twist_fit import FoldedPoints, fit_eq1, fold_branches, table_spring
from twistbeam.lumped.wagner import coefficients, curvatures_from, rest_curvatures
from twistbeam.materials import DEFAULT_MATERIAL
from twistbeam.section import STEEL, Material, Section, SectionProperties
from twistbeam.sections.base import FamilySection
from twistbeam.sections.open_v import OpenV

REQUIRED_TESTS: tuple[TestName, ...] = ("twist", "bend_fx", "bend_fz", "bend_mx", "bend_mz")


def _check_results(results: dict[str, VirtualTestResult], n: int) -> None:
    missing = [t for t in REQUIRED_TESTS if t not in results]
    if missing:
        raise InputError(f"results: tests {missing} missing: rule 'all of {REQUIRED_TESTS}'")
    for name in REQUIRED_TESTS:
        r = results[name]
        if r.test != name:
            raise InputError(f"results[{name!r}].test = {r.test!r}: rule 'keys match tests'")
        nr = n_links_of(r)
        if nr != n:
            raise InputError(f"results[{name!r}]: computed with n = {nr} links: rule 'equal to "
                             f"settings.n = {n}'")
        if r.linear:
            raise InputError(f"results[{name!r}] is a linear run: rule 'identify from the "
                             "nonlinear virtual tests'")


def _check_length(results: dict[str, VirtualTestResult], template: BeamTemplate) -> None:
    """The virtual tests' stations must end at y = L/2 of the template's beam."""
    for name, r in results.items():
        y_end = float(np.max(r.station_y))
        if abs(y_end - 0.5 * template.length) > 1e-9:
            raise InputError(f"results[{name!r}]: computed on a beam of length "
                             f"{2 * y_end:.6g} m: rule 'equal to the template length "
                             f"{template.length:.6g} m'")


def twist_points(results: dict[str, VirtualTestResult], n: int, ref_xz: tuple[float, float],
                 source: MomentSource = "statics"):
    """Per hinge of the whole beam: the folded twist-test points (`FoldedPoints`: angle [rad],
    moment [N m], branch asymmetry), and the HingeCurves they came from."""
    cur = hinge_curves(results["twist"], n, ref_xz, source, "hinge")
    pts: list[FoldedPoints] = []
    for h, sp in enumerate(cur.spans):
        try:
            pts.append(fold_branches(cur.angles[:, h, 1], cur.moments[:, h, 1]))
        except ValueError as e:
            raise InputError(f"twist test, hinge {sp.i}: {e}") from None
    return pts, cur


def bending_stiffness(results: dict[str, VirtualTestResult], n: int,
                      ref_xz: tuple[float, float], source: MomentSource = "statics",
                      at: MomentAt = "hinge") -> dict[str, dict[str, np.ndarray]]:
    """Whole-beam bending stiffness per hinge [N m/rad]: {'kx'|'kz': {'force'|'moment': (n-1,)}}.

    Identified on the half beam's hinges and mirrored (hinge j <-> n - 2 - j); the clamp hinge
    of an even n is the middle hinge, whose whole-beam stiffness is half the half-test value.
    """
    out: dict[str, dict[str, np.ndarray]] = {"kx": {}, "kz": {}}
    for test, (spring, comp, case) in BENDING_TESTS.items():
        cur = hinge_curves(results[test], n, ref_xz, source, at if case == "force" else "hinge")
        k = np.full(n - 1, np.nan)
        for h, sp in enumerate(cur.spans):
            kh = secant_fit(cur.angles[1:, h, comp], cur.moments[1:, h, comp])
            if not kh > 0:
                raise InputError(f"test {test}: hinge {sp.i} stiffness {kh:.4g} N m/rad: rule "
                                 "'bending stiffness > 0' (check load and rotation signs)")
            k[sp.i] = kh * sp.full_beam_factor
            k[n - 2 - sp.i] = k[sp.i]
        if np.any(np.isnan(k)):
            raise InternalError(f"test {test}: hinges {np.flatnonzero(np.isnan(k))} not covered")
        out[spring][case] = k
    return out


def build_lumped_beam(design: Design, results: dict[str, VirtualTestResult],
                      settings: IdentifySettings | None = None,
                      template: BeamTemplate | None = None,
                      material: Material | None = None) -> LumpedBeam:
    """The LumpedBeam of `design` from its nonlinear virtual-test results (no FE is run).

    template: the beam geometry the results were computed on (default `BeamTemplate()`); the
    results' station positions must span its length. material: the one the FE ran with
    (default `twistbeam.section.STEEL`): the links' density, the axial and shear springs'
    E and G."""
    s = settings or IdentifySettings()
    template = template or BeamTemplate()
    _check_results(results, s.n)
    _check_length(results, template)
    section = Section(design, template, material or STEEL)
    return _assemble(results, s, template, section, section.properties,
                     lambda: link_mass_properties(section, s.n),
                     lambda: rest_curvatures(section), design.T, design.as_mm(), None)


def build_family_lumped_beam(section: FamilySection, results: dict[str, VirtualTestResult],
                             settings: IdentifySettings | None = None) -> LumpedBeam:
    """The LumpedBeam of a section of any family (`twistbeam.sections`) from its nonlinear
    virtual-test results (`twistbeam.fe.virtual_tests.run_section_test`), identified as the
    V's: the same hinge angles, springs, shear springs and stress model. What the V takes
    from its `Section` comes from the family's own definition: the shear centre (the FE
    station axis) from its sectionproperties analysis; the links' mass properties and the
    Wagner coupling's integrals from its wall quadrature (prismatic links, exact for a
    prismatic section; a section varying along the beam is refused). The open V goes through
    `build_lumped_beam` (the same numbers as before)."""
    if isinstance(section, OpenV):
        return _named_material(section, build_lumped_beam(
            section.design, results, settings, section.template, section.material))
    s = settings or IdentifySettings()
    template = section.template
    _check_results(results, s.n)
    _check_length(results, template)
    if type(section).mesh_rows is not FamilySection.mesh_rows:
        raise InputError(f"family = {section.family!r}: rule 'a prismatic section' (the "
                         "lumped links of a section varying along the beam are not built)")
    props = section.properties
    g = section.wall_geometry

    def links() -> list:
        return links_from_geometry(g.area, g.centroid, g.Ix, g.Iz, g.Ixz,
                                   section.material.rho, template.length, s.n)

    def chi() -> tuple[float, float]:
        return curvatures_from(g.Ix, g.Iz, g.Ixz,
                               *section.monosymmetry_integrals(props.shear_centre))

    return _named_material(section, _assemble(results, s, template, section, props, links,
                                              chi, section.thickness, None, section.key()))


def _named_material(section: FamilySection, beam: LumpedBeam) -> LumpedBeam:
    """The beam with its material named in its provenance when it is not the project's
    steel (S355), so that the evaluation takes that material's weld data and buckling
    stiffness (`Provenance.material`)."""
    if section.material_name == DEFAULT_MATERIAL:
        return beam
    m = section.material_data
    beam.provenance = beam.provenance.model_copy(update={"material": {
        "name": m.name, "E": m.E, "nu": m.nu, "density": m.density,
        "from": "identified from the FE in this material"}})
    return beam


def _assemble(results: dict[str, VirtualTestResult], s: IdentifySettings,
              template: BeamTemplate, section: Section | FamilySection,
              props: SectionProperties, links_fn: Callable[[], list],
              chi_fn: Callable[[], tuple[float, float]], thickness: float,
              design_mm: dict[str, float] | None, family: dict[str, Any] | None
              ) -> LumpedBeam:
    """The identification proper (results checked): hinge springs and points, links, shear
    springs, Wagner coupling and stress model, then the diagnostics."""
    n = s.n
    ref_xz = props.shear_centre   # the FE station reference axis (contract)
    hinge_xz = props.shear_centre if s.hinge_placement == "shear_centre" else props.centroid
    links = links_fn()

    pts, tcur = twist_points(results, n, ref_xz, s.moment_source)
    springs_eq1, springs_tab, res_eq1 = [], [], []
    for fp in pts:
        x, f = fp.x, fp.f
        e, r = fit_eq1(x, f)
        springs_eq1.append(e)
        res_eq1.append(r.as_dict())
        springs_tab.append(table_spring(x, f))
    bend = bending_stiffness(results, n, ref_xz, s.moment_source, s.bending_moment_at)

    def pick(d: dict[str, np.ndarray]) -> np.ndarray:
        return 0.5 * (d["force"] + d["moment"]) if s.bending_average == "mean" \
            else d[s.bending_average]

    kx, kz = pick(bend["kx"]), pick(bend["kz"])
    L = section.template.length
    trans = None
    span_len = np.array([(sp.hi - sp.lo) * L / (2 * n) for sp in hinge_spans(n)])
    coupling = coefficients(chi_fn(), kx, kz, span_len) if s.twist_bending \
        else np.zeros((n - 1, 2))
    shear = shear_stiffness(results, n, section, ref_xz) if s.shear_springs else None
    if shear is not None:
        axial = section.material.E * props.area / span_len
        trans = np.column_stack([shear["sx"], axial, shear["sz"]])
    hinges = []
    for i in range(n - 1):
        y = -L / 2 + (i + 1) * L / n
        main, alt = (springs_tab[i], springs_eq1[i]) if s.twist_form == "table" \
            else (springs_eq1[i], springs_tab[i])
        hinges.append(Hinge(point=[float(hinge_xz[0]), float(y), float(hinge_xz[1])],
                            kx=float(kx[i]), kz=float(kz[i]), twist=main,
                            twist_alternative=alt,
                            translational=None if trans is None else trans[i].tolist(),
                            twist_bending=[float(v) for v in coupling[i]]))
    beam_stress = None
    if s.stress and all(results[t].shell_forces is not None for t in REQUIRED_TESTS):
        beam_stress = identify_stress(results, n, ref_xz, thickness, s.stress_points)
    # what the virtual-test results came from: the shell FE, or closed-form beam theory
    source = (SYNTHETIC if all(r.code_version == SYNTHETIC_CODE_VERSION for r in results.values())
              else IDENTIFIED)
    beam = LumpedBeam(n=n, length=L, hinge_placement=s.hinge_placement, links=links,
                      hinges=hinges, stress=beam_stress,
                      provenance=Provenance(source=source, design_mm=design_mm, family=family))

    # diagnostics: telescoping of the hinge angles, chain vs FE for both twist forms
    rt = results["twist"]
    fe_end = end_to_end(np.asarray(rt.rotation, float))[:, 1]
    sum_h = tcur.angles[:, :, 1].sum(axis=1)
    load_t = tcur.moments[:, 0, 1]
    diag: dict[str, Any] = {
        "twist_telescoping_max_rad": float(np.abs(sum_h - fe_end).max()),
        "eq1_fit_residual": res_eq1,
        "eq1_fit_residual_rms_max": float(max(r["rms"] for r in res_eq1)),
        "twist_branches": {"n_positive": pts[0].n_positive, "n_negative": pts[0].n_negative},
        # + vs - twist branch at equal hinge angle, |dM| / max|M| (0: one branch, or an
        # exactly mirrored one); the odd spring is their average
        "twist_branch_asymmetry": [fp.asymmetry_max_rel for fp in pts],
        "twist_branch_asymmetry_max": float(max(fp.asymmetry_max_rel for fp in pts)),
        "bending_stiffness": {k: {c: v.tolist() for c, v in d.items()} for k, d in bend.items()},
        "shear_stiffness": None if shear is None else {k: v.tolist() for k, v in shear.items()},
    }
    for form in ("table", "eq1"):
        b = beam_with_twist_form(beam, form)
        diag[f"twist_chain_error_{form}"] = chain_twist_error(b, load_t, fe_end)
    diag["bending_chain_error"] = chain_bending_errors(beam, results)
    beam.provenance = Provenance(
        source=source, design_mm=design_mm, family=family, identify_settings=s,
        fe_settings=rt.settings,
        fe_code_version=rt.code_version, code_version=twistbeam.__version__,
        identification=Identification.model_validate(diag), beam=template.key())
    return beam


def beam_with_twist_form(beam: LumpedBeam, form: str) -> LumpedBeam:
    """A copy of `beam` whose hinges use the twist spring of kind `form` ('eq1'|'table')."""
    b = beam.model_copy(deep=True)
    for h in b.hinges:
        if h.twist.kind != form:
            if h.twist_alternative is None or h.twist_alternative.kind != form:
                raise InputError(f"twist form {form!r} not available in this beam")
            h.twist, h.twist_alternative = h.twist_alternative, h.twist
    return b


def chain_twist_error(beam: LumpedBeam, moments: np.ndarray, fe_end: np.ndarray) -> dict:
    """Chain (closed-form statics) end twist vs FE end twist at each loaded step:
    largest relative error [-] and largest absolute error [deg]."""
    m = np.asarray(moments, float)
    sel = loaded_steps(m)
    ch = twist_end(beam, m[sel])
    fe = np.asarray(fe_end)[sel]
    return {"max_rel": float(np.max(np.abs(ch - fe) / np.abs(fe))),
            "max_abs_deg": float(np.degrees(np.max(np.abs(ch - fe))))}


def chain_bending_errors(beam: LumpedBeam, results: dict[str, VirtualTestResult]) -> dict:
    """Chain (closed-form statics) tip deflection and rotation vs FE per bending test:
    largest relative error over the loaded steps."""
    out = {}
    for test, (_, comp, _) in BENDING_TESTS.items():
        r = results[test]
        sel = loaded_steps(r.load)
        d, rot = bending_tip(beam, test, r.load[sel])
        dcomp = 2 if comp == 0 else 0
        fe_d = r.ref_displacement[sel, 1, dcomp]
        fe_r = r.ref_displacement[sel, 1, 3 + comp]
        out[test] = {"deflection_max_rel": float(np.max(np.abs(d - fe_d) / np.abs(fe_d))),
                     "rotation_max_rel": float(np.max(np.abs(rot - fe_r) / np.abs(fe_r)))}
    return out


def identify(design: Design, settings: IdentifySettings | None = None, *,
             cache_dir=None, processes: int = 1,
             template: BeamTemplate | None = None) -> LumpedBeam:
    """Run (or take from the cache) the five nonlinear virtual tests and identify the beam.

    template: the beam geometry (length from the vehicle, included angle); default
    `BeamTemplate()`, the baseline car's 1.2 m beam."""
    s = settings or IdentifySettings()
    template = template or BeamTemplate()
    fe_settings = fe_settings_for(s)
    results = run_virtual_tests(design, fe_settings, cache_dir=cache_dir, processes=processes,
                                template=template)
    return build_lumped_beam(design, results, s, template)


def fe_settings_for(s: IdentifySettings) -> FESettings:
    """FESettings for an IdentifySettings: its `fe` (whose mesh has n links, checked when the
    settings were built) or the FE defaults with the mesh aligned to n (and >= 48 element rows
    along the beam)."""
    if s.fe is None:
        # keep >= 48 element rows along the beam for every n (docs/conventions.md §7), as
        # `twistbeam validate lumped` does
        return FESettings(mesh=MeshSpec(n_links=s.n,
                                        along_per_half_link=max(1, -(-24 // s.n))))
    return s.fe

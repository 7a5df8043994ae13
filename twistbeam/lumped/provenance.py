"""Where a LumpedBeam came from: typed provenance and identification diagnostics.

Every LumpedBeam carries a `Provenance`: the design and code version that produced it, and,
depending on its source, the identification settings with the FE settings and the
identification's own diagnostics (`Identification`), or the surrogate that predicted it
(`SurrogatePrediction`). Units are named in the field names and descriptions.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from twistbeam.errors import InputError
from twistbeam.fe.results import TestName
from twistbeam.fe.settings import FESettings
from twistbeam.lumped.settings import IdentifySettings

# What produced a LumpedBeam (`Provenance.source`), one name per producer:
#: identified from the nonlinear shell FE virtual tests
IDENTIFIED = "nonlinear shell FE virtual tests + identification (twistbeam.lumped.identify)"
#: identified from closed-form beam-theory virtual tests (pipeline tests, no FE)
SYNTHETIC = "synthetic virtual tests (twistbeam.lumped.synthetic), no FE"
#: built directly from beam theory, no identification
THEORY = "beam theory (twistbeam.lumped.theory)"
#: predicted by an RBF surrogate
SURROGATE = "surrogate (twistbeam.surrogate)"


class _Record(BaseModel):
    model_config = ConfigDict(extra="forbid")


class FitResidual(_Record):
    """Residual of the Eq. 1 fit at one hinge, relative to the largest moment [-]."""

    rms: float
    max: float


class TwistBranches(_Record):
    """Number of load steps in the + and - twist branches of the twist test."""

    n_positive: int
    n_negative: int


class CaseStiffness(_Record):
    """One bending stiffness per hinge [N m/rad] from the force case and the moment case."""

    force: list[float]
    moment: list[float]


class BendingStiffness(_Record):
    """Per-case hinge bending stiffnesses of the x and z springs (paper, Figure 8)."""

    kx: CaseStiffness
    kz: CaseStiffness


class ShearStiffness(_Record):
    """Transverse shear compliance per unit length cx, cz [m/N m] and the hinges'
    translational spring stiffnesses sx, sz [N/m] (`twistbeam.lumped.shear`)."""

    cx: float
    sx: list[float]
    cz: float
    sz: list[float]


class ChainError(_Record):
    """Chain vs FE end twist over the loaded steps: largest relative [-] and absolute [deg]
    error."""

    max_rel: float
    max_abs_deg: float


class BendingChainError(_Record):
    """Chain vs FE tip deflection and rotation of one bending test, largest relative error."""

    deflection_max_rel: float
    rotation_max_rel: float


class Identification(_Record):
    """Diagnostics of one identification (what the chain reproduces of its own FE)."""

    twist_telescoping_max_rad: float = Field(
        description="|sum of hinge angles - FE end twist|, largest over the steps [rad]")
    eq1_fit_residual: list[FitResidual]
    eq1_fit_residual_rms_max: float
    twist_branches: TwistBranches
    twist_branch_asymmetry: list[float] = Field(
        description="per hinge: + vs - branch at equal angle, |dM| / max|M| [-]")
    twist_branch_asymmetry_max: float
    bending_stiffness: BendingStiffness
    shear_stiffness: ShearStiffness | None
    twist_chain_error_table: ChainError
    twist_chain_error_eq1: ChainError
    bending_chain_error: dict[TestName, BendingChainError]


class SurrogatePrediction(_Record):
    """The surrogate that predicted a LumpedBeam."""

    surrogate_id: str
    normalised: list[float] = Field(description="design variables in [-1, 1]")
    extrapolated: bool = Field(description="outside the training samples' bounds")
    training_source: str | None = None
    settings: dict[str, object] = Field(
        description="the surrogate's settings, recorded as given (twistbeam.surrogate)")


class Provenance(_Record):
    """Design, settings and code version that produced a LumpedBeam."""

    source: str = Field(min_length=1, description="which model produced the beam (no "
                        "default: every producer names itself, e.g. IDENTIFIED, THEORY, "
                        "SURROGATE, SYNTHETIC)")
    design_mm: dict[str, float] | None = Field(
        None, description="L_upper, L_lower, T, R [mm]")
    family: dict[str, object] | None = Field(
        None, description="a non-V section family's key (`FamilySection.key()`: family, "
        "material, parameters in the units of their names); None for the open V")
    material: dict[str, object] | None = Field(
        None, description="the library material of the beam when it is not the project's "
        "steel S355 (scaled to it by `twistbeam.surrogate.material_scale`, or identified from "
        "the FE in it): name, E [Pa], nu [-], density [kg/m^3], where from; None: S355")
    code_version: str | None = None
    identify_settings: IdentifySettings | None = None
    fe_settings: FESettings | None = None
    fe_code_version: str | None = None
    identification: Identification | None = None
    surrogate: SurrogatePrediction | None = None
    beam: dict[str, float] | None = Field(
        None, description="beam geometry the beam was built for (`twistbeam.design.BeamTemplate."
        "key()`: length_mm, included_angle_deg, min_straight_mm)")

    def diagnostics(self) -> Identification:
        """The identification diagnostics; a clear error for beams that were not identified
        (beam theory, surrogate predictions)."""
        if self.identification is None:
            raise InputError(f"beam from {self.source!r}: no identification diagnostics "
                             "(only FE-identified beams have them)")
        return self.identification

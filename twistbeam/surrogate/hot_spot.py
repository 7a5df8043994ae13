"""The fatigue evaluation's weld-toe hot-spot models per design (`HotSpotProvider`).

`WeldToeHotSpots(source)` turns a design's lumped beam into its `WeldHotSpotModel`
(`twistbeam.lumped.weld_hotspot`: the IIW structural hot-spot stress at both beam-end weld toes
from the end hinges' loads; `twistbeam.lumped.weld_toe_surrogate.hot_spot_model`), with the
weld-toe unit fields of that design from
- "surrogate" (in the optimisation loop): the weld-toe field surrogate (the shipped one of
  the beam's length, `lumped.weld_toe_surrogate.shipped_path`, or `surrogate_file`);
- "fe" (verification of the picks, studies): the design's own junction FE
  (`twistbeam.fe.junction.build_junction`, six linear shell solves, 12-35 s; the fields are
  cached per process and design).
The design is the beam's `provenance.design_mm`. No model (None: the fatigue evaluation falls
back to the interim measure and the response `fatigue_iiw_hotspot` = 0 says so) when the beam
has no design, when the surrogate file is missing, or when the beam length differs from the
surrogate's (its fields belong to one beam length; a vehicle with another needs its own
campaign, or source "fe"). `reason(beam)` says which.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Literal

from twistbeam.design import Design
from twistbeam.fatigue.stress_measure import HotSpotModel
from twistbeam.fe.junction import build_junction
from twistbeam.lumped.beam import LumpedBeam
from twistbeam.lumped.weld_hotspot import WeldHotSpotModel, WeldToe
from twistbeam.lumped.weld_toe_surrogate import WeldToeSurrogate, shipped_path
from twistbeam.mesh import MeshSettings

Source = Literal["surrogate", "fe"]

# the surrogate's length check: the beam lengths are the vehicle file's, equal to rounding
_LENGTH_TOL = 1e-6  # [m]


@lru_cache(maxsize=4)
def _surrogate(path: str) -> WeldToeSurrogate:
    return WeldToeSurrogate.load(path)


@lru_cache(maxsize=4)
def _shipped_files(folder: str, stamp: int) -> tuple[Path, ...]:
    # the shipped weld-toe surrogates, listed once per state of their folder (stamp: its
    # modification time; listing it per design cost ~0.3 ms, twice per evaluation)
    return tuple(sorted(Path(folder).glob("weld_toe_surrogate*.json")))


@lru_cache(maxsize=64)
def _fe_toe(key: tuple[float, float, float, float], length: float) -> WeldToe:
    design = Design(*key)
    j = build_junction(design, length=length, mesh=MeshSettings())
    toe = WeldToe.from_junction(j, length, design.T)
    toe.provenance["source"] = "design's own junction FE (fe.junction)"
    return toe


@lru_cache(maxsize=256)
def _surrogate_toe(path: str, key: tuple[float, float, float, float]) -> WeldToe:
    return _surrogate(path).predict(Design(*key))


def design_of(beam: LumpedBeam) -> Design | None:
    """The design a beam was built for (its provenance), None if it does not say."""
    mm = beam.provenance.design_mm
    if mm is None:
        return None
    return Design.from_mm(mm["L_upper"], mm["L_lower"], mm["T"], mm["R"])


@dataclass(frozen=True)
class WeldToeHotSpots:
    """`HotSpotProvider`: beam -> its IIW weld-toe hot-spot model (module docstring).
    surrogate_file: the weld-toe surrogate (None: the shipped one); picklable."""

    source: Source = "surrogate"
    surrogate_file: str | None = None

    def _path(self, beam: LumpedBeam) -> Path | None:
        """The surrogate file for the beam: `surrogate_file`, else the shipped one whose beam
        length is the beam's (one per shipped vehicle); None if none is."""
        if self.surrogate_file:
            return Path(self.surrogate_file)
        folder = shipped_path().parent
        try:
            stamp = folder.stat().st_mtime_ns
        except OSError:
            return None
        for f in _shipped_files(str(folder), stamp):
            if abs(_surrogate(str(f)).length - beam.length) <= _LENGTH_TOL:
                return f
        return None

    def reason(self, beam: LumpedBeam) -> str | None:
        """Why there is no hot-spot model for `beam` (None: there is one)."""
        return self._resolve(beam)[0]

    def _resolve(self, beam: LumpedBeam) -> tuple[str | None, Design | None, Path | None]:
        """(`reason`, the beam's design, the surrogate file) in one pass (an evaluation asks
        for both the reason and the toe: the file was looked up twice per design)."""
        d = design_of(beam)
        if d is None:
            return "the beam's provenance names no design", None, None
        if self.source == "fe":
            return None, d, None
        path = self._path(beam)
        if path is None:
            return (f"beam length {beam.length * 1e3:g} mm: no shipped weld-toe surrogate for "
                    "it (benchmarks/weld_toe_campaign.py --vehicle V --ship)"), d, None
        if not path.exists():
            return (f"no weld-toe surrogate at {path} (benchmarks/weld_toe_campaign.py "
                    "--ship)"), d, path
        sur = _surrogate(str(path))
        if abs(beam.length - sur.length) > _LENGTH_TOL:
            return (f"beam length {beam.length * 1e3:g} mm: the weld-toe surrogate is for "
                    f"{sur.length * 1e3:g} mm"), d, path
        return None, d, path

    def toe(self, beam: LumpedBeam) -> WeldToe | None:
        """The design's weld-toe unit fields, None where `reason` names one."""
        why, d, path = self._resolve(beam)
        if why is not None or d is None:
            return None
        key = (d.L_upper, d.L_lower, d.T, d.R)
        if self.source == "fe":
            return _fe_toe(key, float(beam.length))
        assert path is not None  # _resolve found it
        return _surrogate_toe(str(path), key)

    def __call__(self, beam: LumpedBeam) -> HotSpotModel | None:
        toe = self.toe(beam)
        return None if toe is None else WeldHotSpotModel(beam, toe)

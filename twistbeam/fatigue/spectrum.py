"""Load spectra: a block of wheel-load events, repeated over the design life (TOML files).

Format (`twistbeam/data/spectra/*.toml`, docs/fatigue.md section 3), units in the names::

    name = "compact-proving-ground"
    description = "..."
    block_km = 10.0            # distance one block stands for [km]
    design_life_km = 8000.0    # the design life in the same distance [km]

    [[events]]                 # one constant-amplitude event, in the block's order
    name = "pave roll 10 mm"
    cycles = 4000              # cycles per block (integer >= 1)
    opposite_stroke_mm = 10.0  # left wheel +a, right -a (signed: a < 0 = the other way)
    lateral_force_N = 0.0      # per wheel at the contact patch, +y on both (left-hand turn)
    braking_force_N = 0.0      # per wheel at the contact patch, rearward (-x)
    reversed = true            # true: cycles between the state and its opposite;
                               # false: between zero and the state (braking, one-sided)

An event with both a stroke and a lateral force is a cornering event (the outer wheel in
bump: a left-hand turn is opposite_stroke_mm < 0 with lateral_force_N > 0). Optional
``[[histories]]``: wheel-force time histories in CSV (columns `opposite_stroke_mm`,
`lateral_force_N`, `braking_force_N`, any subset; one row per time step; `repeats` per
block), counted by rainflow after the stress history is formed.

Strict: numbers must be TOML numbers (no strings, no booleans), finite and within the
bounds below; unknown keys are refused; a bad field is one `SpectrumError` line naming the
file, the field, the value and the rule (CLI exit status 2).
Units: SI inside (`Event.state`: m, N).
"""

from __future__ import annotations

import csv
import os
from functools import lru_cache
from pathlib import Path
from typing import Annotated

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from twistbeam.errors import InputError
from twistbeam.io import load_structured, validation_problems

SPECTRA_DIR = Path(__file__).resolve().parent.parent / "data" / "spectra"
DEFAULT_SPECTRUM = "compact-proving-ground"
CHANNELS: tuple[str, ...] = ("opposite_stroke_mm", "lateral_force_N", "braking_force_N")

Num = Annotated[float, Field(strict=True, allow_inf_nan=False)]


class SpectrumError(InputError):
    """A spectrum file that breaks a rule (file, field, value, rule)."""


class Event(BaseModel):
    """One constant-amplitude event of a block (module docstring)."""

    model_config = ConfigDict(extra="forbid", strict=True)

    name: str = Field(min_length=1)
    cycles: int = Field(ge=1, le=10**9)
    opposite_stroke_mm: Num = Field(0.0, ge=-200.0, le=200.0)
    lateral_force_N: Num = Field(0.0, ge=-2e4, le=2e4)
    braking_force_N: Num = Field(0.0, ge=-2e4, le=2e4)
    reversed: bool = True

    @model_validator(mode="after")
    def _loaded(self) -> Event:
        if not any(getattr(self, c) != 0.0 for c in CHANNELS):
            raise InputError(f"event {self.name!r}: all amplitudes zero: rule 'at least one of "
                             f"{', '.join(CHANNELS)} non-zero'")
        return self

    def state(self) -> tuple[float, float, float]:
        """(opposite stroke [m], lateral force [N], braking force [N]) of the loaded state."""
        return self.opposite_stroke_mm * 1e-3, self.lateral_force_N, self.braking_force_N


class History(BaseModel):
    """A wheel-load time history in a CSV file beside the spectrum (module docstring)."""

    model_config = ConfigDict(extra="forbid", strict=True)

    name: str = Field(min_length=1)
    file: str = Field(min_length=1)
    repeats: int = Field(1, ge=1, le=10**9)


class Spectrum(BaseModel):
    """A block of events (and histories) and the distances it stands for."""

    model_config = ConfigDict(extra="forbid", strict=True)

    name: str = Field(min_length=1)
    description: str = ""
    block_km: Num = Field(gt=0.0, le=1e6)
    design_life_km: Num = Field(gt=0.0, le=1e8)
    events: list[Event] = Field(default_factory=list)
    histories: list[History] = Field(default_factory=list)

    @model_validator(mode="after")
    def _something(self) -> Spectrum:
        if not self.events and not self.histories:
            raise InputError("events: empty: rule 'at least one event or history'")
        return self

    @property
    def blocks(self) -> float:
        """Blocks in one design life."""
        return self.design_life_km / self.block_km

    def event_states(self) -> np.ndarray:
        """(E, 3) loaded states of the events (m, N, N)."""
        return np.array([e.state() for e in self.events], float).reshape(-1, 3)


def read_history(path: Path) -> np.ndarray:
    """(T, 3) states (m, N, N) of a CSV history; missing columns are zero."""
    try:
        with path.open(newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        raise SpectrumError(f"history file {path}: cannot be read: {e.strerror}") from None
    if not rows:
        raise SpectrumError(f"history file {path}: no rows: rule 'a header and >= 2 rows'")
    cols = [c for c in (rows[0].keys() or []) if c is not None]
    bad = [c for c in cols if c not in (*CHANNELS, "time_s")]
    if bad or not any(c in CHANNELS for c in cols):
        raise SpectrumError(f"history file {path}: columns {cols}: rule 'time_s (optional) and "
                            f"any of {', '.join(CHANNELS)}'")
    out = np.zeros((len(rows), 3))
    for i, row in enumerate(rows):
        for j, c in enumerate(CHANNELS):
            if c not in row:
                continue
            try:
                v = float(row[c])
            except (TypeError, ValueError):
                v = float("nan")
            if not np.isfinite(v):
                raise SpectrumError(f"history file {path}: row {i + 2}, {c} = {row[c]!r}: "
                                    "rule 'a finite number'")
            out[i, j] = v
    out[:, 0] *= 1e-3
    return out


def load_spectrum(path: str | Path) -> Spectrum:
    """Read and validate a spectrum TOML file (SpectrumError: file, field, value, rule)."""
    path = Path(path)
    try:
        data = load_structured(path, "spectrum file", suffixes=(".toml",))
    except InputError as e:
        raise SpectrumError(str(e)) from None
    try:
        spec = Spectrum.model_validate(data)
    except ValidationError as err:
        raise SpectrumError(f"spectrum file {path}: {validation_problems(err)[0]}") from None
    for h in spec.histories:
        p = Path(h.file) if Path(h.file).is_absolute() else path.parent / h.file
        read_history(p)  # refuse a bad history when the file is read, not mid-run
    return spec


def spectrum_path(name_or_path: str) -> Path:
    """A shipped spectrum by name (`twistbeam/data/spectra/NAME.toml`) or a file path."""
    shipped = SPECTRA_DIR / f"{name_or_path}.toml"
    if shipped.is_file():
        return shipped
    p = Path(name_or_path)
    if p.suffix.lower() == ".toml" and p.is_file():
        return p
    names = sorted(q.stem for q in SPECTRA_DIR.glob("*.toml"))
    raise SpectrumError(f"spectrum = {name_or_path!r}: rule 'a shipped spectrum "
                        f"({', '.join(names)}) or a .toml file'")


@lru_cache(maxsize=16)
def _cached(path: str, mtime: float) -> tuple[Spectrum, tuple[np.ndarray, ...]]:
    spec = load_spectrum(path)
    base = Path(path).parent
    hist = tuple(read_history(Path(h.file) if Path(h.file).is_absolute() else base / h.file)
                 for h in spec.histories)
    return spec, hist


@lru_cache(maxsize=64)
def _resolved(name_or_path: str, cwd: str) -> str:
    # (cwd: a relative path resolves against it)
    return str(spectrum_path(name_or_path).resolve())


def get_spectrum(name_or_path: str = DEFAULT_SPECTRUM) -> tuple[Spectrum, tuple[np.ndarray, ...]]:
    """The spectrum and its histories' states (cached per file and modification time; the
    name's resolution to a file is cached per working directory: resolving it took ~0.2 ms,
    twice per design evaluation)."""
    p = _resolved(name_or_path, os.getcwd())
    try:
        mtime = os.stat(p).st_mtime
    except OSError:  # gone since: resolve again (`spectrum_path` says what is wrong)
        _resolved.cache_clear()
        q = spectrum_path(name_or_path)
        return _cached(str(q.resolve()), q.stat().st_mtime)
    return _cached(p, mtime)

"""What belongs to one browser session, and the server's cache of what sessions share.

A browser session (one tab: the page's ``session`` store lives in the tab's sessionStorage,
so it survives a reload) holds `SessionState`: its id and a reference to the vehicle it works
on. Nothing a session chooses is kept in the server process as "the current" anything: every
callback resolves the session's vehicle reference through the `Workspace`, which caches the
design engines by content (vehicle reference + layout), so two sessions on the same vehicle
share an engine and two on different vehicles never see each other's.

A vehicle reference is one of
- ``default``: the vehicle the server was started with (``twistbeam app --suspension``);
- ``shipped:<file name>``: a vehicle file shipped in twistbeam/data/vehicles;
- ``upload:<folder>``: an upload, saved under ``<out>/vehicles/<folder>/`` with its
  `VehicleChoice` in ``choice.json`` (so it resolves after a server restart too, and the
  browser can only point at folders this server wrote).

A measurement reference (the Rig tab's ``rig-measured`` store, kept in the tab like the
session) is ``measured:<folder>``: K&C curve files uploaded by that tab, saved under
``<out>/measured/<folder>/`` and read with `twistbeam.suspension.measured.read_measured`
(with the folder's column-mapping file, if one was uploaded with them).
"""

from __future__ import annotations

import re
import threading
import uuid
from collections import OrderedDict
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from twistbeam.errors import InputError
from twistbeam.executor import pinned_blas
from twistbeam.io import atomic_write_json
from twistbeam.suspension.kc import KCSettings
from twistbeam.suspension.layout import Layout
from twistbeam.suspension.measured import MeasuredSet, read_measured
from twistbeam.webapp.engine import DesignEngine
from twistbeam.webapp.jobs import JobStore
from twistbeam.webapp.vehicle import VehicleChoice, shipped_vehicle

DEFAULT_VEHICLE = "default"
_UPLOAD = re.compile(r"^upload:([A-Za-z0-9_.-]{1,80})$")
_MEASURED = re.compile(r"^measured:([A-Za-z0-9_.-]{1,80})$")
MAPPING_NAME = "mapping.toml"  # the column-mapping file of a measurement folder


class SessionError(InputError):
    """A session store the server cannot resolve (an unknown vehicle reference)."""


class SessionState(BaseModel):
    """The browser session's own state (the page's ``session`` store)."""

    model_config = ConfigDict(extra="forbid")
    id: str = Field(description="random id of the session (tags its jobs)")
    vehicle: str = Field(DEFAULT_VEHICLE, description="vehicle reference (module docstring)")


def new_session() -> dict[str, str]:
    """A fresh session store (each page load of a new tab gets its own id)."""
    return SessionState(id=uuid.uuid4().hex).model_dump()


def session_of(data: object) -> SessionState:
    """The session of a store value; a missing or malformed store is a new session on the
    default vehicle (a browser whose storage was cleared)."""
    if isinstance(data, dict):
        try:
            return SessionState.model_validate(data)
        except ValueError:
            pass
    return SessionState.model_validate(new_session())


def _layout_key(layout: Layout | None) -> str:
    given = layout.given() if layout is not None else {}
    return ",".join(f"{k}={v!r}" for k, v in sorted(given.items()))


class Workspace:
    """The server's side of the sessions: the default vehicle, the jobs folder, the uploads
    folder and an LRU cache of design engines keyed by (vehicle reference, layout)."""

    def __init__(self, out_dir: Path, default: VehicleChoice | None = None,
                 cache_size: int = 8, solver: Literal["chain", "exudyn"] = "chain") -> None:
        self.out_dir = Path(out_dir)
        # the static solver of every engine (`KCSettings.solver`: 'chain', or 'exudyn', the
        # reference, e.g. for `make bench`'s ratio of the slider latency)
        self.solver = solver
        self.default = default or VehicleChoice()
        self.store = JobStore(self.out_dir / "jobs")
        self.uploads = self.out_dir / "vehicles"
        self.measurements = self.out_dir / "measured"
        self._lock = threading.Lock()
        self._engines: OrderedDict[tuple[str, str], DesignEngine] = OrderedDict()
        self._cache_size = cache_size

    # -- vehicles ----------------------------------------------------------------------------
    def choice(self, ref: str) -> VehicleChoice:
        """The vehicle (and surrogate) files of a reference; `SessionError` if unknown."""
        if ref == DEFAULT_VEHICLE:
            return self.default
        if ref.startswith("shipped:"):
            return shipped_vehicle(ref.removeprefix("shipped:"))
        m = _UPLOAD.match(ref)
        path = self.uploads / m.group(1) / "choice.json" if m else None
        if path is None or not path.exists():
            raise SessionError(f"vehicle = {ref!r}: rule 'default, shipped:<file> or an "
                               f"upload kept in {self.uploads}'")
        return VehicleChoice.model_validate_json(path.read_text())

    def add_upload(self, folder: Path, choice: VehicleChoice) -> str:
        """Keep an upload's choice in its folder (under `uploads`); returns its reference."""
        folder = Path(folder)
        if folder.parent.resolve() != self.uploads.resolve():
            raise SessionError(f"upload folder = {str(folder)!r}: rule 'under {self.uploads}'")
        atomic_write_json(folder / "choice.json", choice.model_dump(mode="json"))
        return f"upload:{folder.name}"

    # -- measurements ------------------------------------------------------------------------
    def measurement_folder(self, ref: str) -> Path:
        """The folder of a measurement reference; `SessionError` if it is not one this
        server wrote."""
        m = _MEASURED.match(ref)
        folder = self.measurements / m.group(1) if m else None
        if folder is None or not folder.is_dir():
            raise SessionError(f"measured = {ref!r}: rule 'a measurement uploaded to this "
                               f"server, kept in {self.measurements}'")
        return folder

    def add_measurement(self, folder: Path) -> str:
        """The reference of a measurement folder (under `measurements`)."""
        folder = Path(folder)
        if folder.parent.resolve() != self.measurements.resolve():
            raise SessionError(f"measurement folder = {str(folder)!r}: rule 'under "
                               f"{self.measurements}'")
        return f"measured:{folder.name}"

    def measured(self, ref: str) -> MeasuredSet:
        """The `MeasuredSet` of a measurement reference (read again on each call: the files
        are small and it keeps no state in the server)."""
        folder = self.measurement_folder(ref)
        mapping = folder / MAPPING_NAME
        return read_measured(folder, mapping if mapping.exists() else None)

    # -- engines -----------------------------------------------------------------------------
    def engine(self, ref: str, layout: Layout | None = None) -> DesignEngine:
        """The design engine of a vehicle reference with `layout` applied (None: the
        vehicle's own); its baseline is the vehicle's own design and layout. Built on first
        use (the surrogate checked against the vehicle's beam: `SurrogateError`)."""
        key = (ref, _layout_key(layout))
        with self._lock:
            hit = self._engines.get(key)
            if hit is not None:
                self._engines.move_to_end(key)
                return hit
            if key[1]:
                own = self._own_engine(ref)
                eng = DesignEngine(own.beam_model, own.model_name, template=own.vehicle,
                                   settings=own.settings)
                eng.set_layout(layout)
            else:
                eng = self._own_engine(ref)
            self._keep(key, eng)
            return eng

    def _own_engine(self, ref: str) -> DesignEngine:
        key = (ref, "")
        hit = self._engines.get(key)
        if hit is not None:
            return hit
        choice = self.choice(ref)
        template = choice.template()
        with pinned_blas():  # a surrogate may compute at load: as the job workers do
            sur = choice.surrogate()
        eng = DesignEngine(sur.predict, f"{model_label(choice, sur.meta.get('samples'))}, "
                           f"vehicle '{template.name}'", template=template,
                           settings=KCSettings(solver=self.solver))
        self._keep(key, eng)
        return eng

    def _keep(self, key: tuple[str, str], eng: DesignEngine) -> None:
        self._engines[key] = eng
        while len(self._engines) > self._cache_size:
            self._engines.popitem(last=False)


def model_label(choice: VehicleChoice, samples: object = None) -> str:
    """How the beam model of a vehicle choice is named on the page."""
    if choice.surrogate_file is not None:
        return f"surrogate {Path(choice.surrogate_file).name}"
    return f"shipped surrogate ({samples if samples is not None else '?'} FE samples)"

"""`create_app` builds the Dash app on a `Workspace` (engines and jobs of the browser
sessions); `serve` runs it on a local address; `snapshot` renders the page to a PNG in the
system Chromium."""

from __future__ import annotations

import ipaddress
import logging
import socket
from pathlib import Path
from typing import Any, Literal

from dash import Dash

from twistbeam.webapp import request_guard
from twistbeam.webapp.callbacks import register
from twistbeam.webapp.components import STROKE_MAX_MM, page
from twistbeam.webapp.pages.first_view import first_view
from twistbeam.webapp.pages.vehicle import vehicle_text
from twistbeam.webapp.session import DEFAULT_VEHICLE, Workspace, new_session
from twistbeam.webapp.variables import variable_specs
from twistbeam.webapp.vehicle import VehicleChoice

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync"]


def create_app(out_dir: Path = Path("results/app"), vehicle: VehicleChoice | None = None,
               solver: Literal["chain", "exudyn"] = "chain") -> Dash:
    """The app on a default vehicle (default: the shipped baseline car and surrogate; its
    surrogate refused with `SurrogateError` if trained for another beam), jobs kept in
    ``out_dir/jobs``, the K&C on `solver` (`KCSettings.solver`). Each browser session works
    on a vehicle of its own (`twistbeam.webapp.session`)."""
    ws = Workspace(Path(out_dir), vehicle or VehicleChoice(), solver=solver)
    engine = ws.engine(DEFAULT_VEHICLE)  # checked (and a mismatch refused) before serving
    specs = variable_specs(engine.space)
    # the first page's design view (the baseline at the stroke slider's initial stroke),
    # drawn once now: the figure code is warmed (and with the Exudyn K&C its multibody
    # model built) before the first browser asks (issue 26), and every new page's layout
    # carries it, so its responses table and plots come with the page (issue 27)
    first = first_view(ws, [s.name for s in specs], float(STROKE_MAX_MM))
    app = Dash(__name__, title="twistbeam", update_title=None,
               suppress_callback_exceptions=False,
               assets_folder=str(Path(__file__).with_name("assets")))

    def layout() -> Any:
        # called per page load: a new tab gets a new session id (a reload keeps the one in
        # the tab's sessionStorage, which the store prefers over this initial value)
        return page(specs, engine.model_name, vehicle_text(engine.vehicle), new_session(),
                    str(ws.store.root), first)

    app.layout = layout
    register(app, ws, specs)
    request_guard.install(app)  # every callback request checked before a callback runs
    app._twistbeam = {"workspace": ws}  # type: ignore[attr-defined]  # for tests
    return app


def is_loopback(host: str) -> bool:
    """True if `host` names only this machine (127.0.0.0/8, ::1, localhost)."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def free_port(host: str = "127.0.0.1") -> int:
    with socket.socket() as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])


def serve(app: Dash, host: str = "127.0.0.1", port: int = 8050) -> None:
    """Run the app's (threaded, single-process) server until interrupted."""
    logging.getLogger("werkzeug").setLevel(logging.WARNING)
    app.run(host=host, port=port, debug=False, threaded=True)


def snapshot(url: str, path: Path, width: int = 1500, height: int = 1250,
             wait_for: str = "#responses-table") -> Path:
    """Load `url` in the system Chromium (Playwright) and save a full-page PNG."""
    # lazy: the browser driver, for browser checks only
    from playwright.sync_api import sync_playwright

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        try:
            page_ = browser.new_page(viewport={"width": width, "height": height})
            page_.goto(url)
            page_.wait_for_selector(wait_for, timeout=60_000)
            page_.wait_for_timeout(800)  # let plotly finish drawing the 3-D scene
            page_.screenshot(path=str(path), full_page=True)
        finally:
            browser.close()
    return path

"""`twistbeam app`: the web app (Dash + Plotly) on a local address."""

from __future__ import annotations

import socket
import threading
import time
from pathlib import Path

import typer

from twistbeam.cli.app import SOLVER_HELP, UserError, app, check_solver, console, err_console
from twistbeam.cli.vehicle_cmd import SUSPENSION_HELP
from twistbeam.io import check_output_path

SURROGATE_HELP = ("surrogate file of the design view and the jobs (default: the vehicle file's "
                  "sibling <stem>.surrogate.json if present, else the shipped surrogate); "
                  "refused if trained for another beam")


def _check_port(host: str, port: int) -> None:
    if not 1 <= port <= 65535:
        raise UserError(f"--port = {port}: rule '1 <= port <= 65535'")
    try:
        with socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET) as s:
            s.bind((host, port))
    except OSError as e:
        raise UserError(f"--host {host} --port {port}: cannot listen there ({e.strerror}): "
                        "rule 'a free port on an address of this machine' (try --port 0 "
                        "for any free port)") from None


@app.command("app")
def app_command(
    host: str = typer.Option("127.0.0.1", "--host",
                             help="address to listen on (default: this machine only)"),
    port: int = typer.Option(8050, "--port", help="TCP port (0: any free port)"),
    out: Path = typer.Option(Path("results/app"), "-o", "--out",
                             help="folder of the app's jobs (kept across restarts)"),
    snapshot: Path | None = typer.Option(
        None, "--snapshot", help="render the page to this PNG in the system Chromium and "
        "exit (no server left running)"),
    suspension: Path | None = typer.Option(None, "--suspension", help=SUSPENSION_HELP),
    surrogate: Path | None = typer.Option(None, "--surrogate", help=SURROGATE_HELP),
    solver: str = typer.Option("chain", "--solver", help=SOLVER_HELP),
) -> None:
    """The design app in the browser: section, 3-D suspension, K&C vs baseline, optimise,
    FE verify, export. Serves on 127.0.0.1 unless --host says otherwise."""
    # lazy: CLI start-up (`twistbeam --help` loads no pipeline module)
    from twistbeam.webapp import create_app, serve
    from twistbeam.webapp import snapshot as take_snapshot
    from twistbeam.webapp.server import free_port, is_loopback
    from twistbeam.webapp.vehicle import VehicleChoice

    if not host.strip() or not host.isprintable() or host != host.strip():  # '', NUL, ' x'
        raise UserError(f"--host = {host!r}: rule 'an address or host name (127.0.0.1: this "
                        "machine only)'")
    check_solver(solver)
    check_output_path(out, option="-o", kind="dir", inputs=[suspension, surrogate])
    if snapshot is not None:
        check_output_path(snapshot, option="--snapshot", suffixes=(".png",),
                          inputs=[suspension, surrogate])
        host, port = "127.0.0.1", free_port()
    elif port == 0:
        port = free_port(host)
    _check_port(host, port)
    if not is_loopback(host):
        err_console.print(f"[bold yellow]warning:[/] --host {host} exposes the app to other "
                          "machines on the network; it has no login and runs jobs on this "
                          "machine", highlight=False)
    for p, opt in ((suspension, "--suspension"), (surrogate, "--surrogate")):
        if p is not None and not p.is_file():  # '' is the folder '.'
            raise UserError(f"{opt} {p}: {'is a directory' if p.is_dir() else 'not found'}: "
                            "rule 'an existing file'")
    # the vehicle and its surrogate are checked (and a mismatch refused) before serving
    web = create_app(out, vehicle=VehicleChoice.of(suspension, surrogate),
                     solver="exudyn" if solver == "exudyn" else "chain")
    url = f"http://{'[' + host + ']' if ':' in host else host}:{port}/"
    if snapshot is None:
        console.print(f"twistbeam app: {url}  (Ctrl+C to stop)", highlight=False)
        serve(web, host, port)
        return
    threading.Thread(target=serve, args=(web, host, port), daemon=True).start()
    for _ in range(100):  # wait for the server to accept connections
        try:
            socket.create_connection((host, port), timeout=0.2).close()
            break
        except OSError:
            time.sleep(0.1)
    console.print(f"app view: {take_snapshot(url, snapshot)}")

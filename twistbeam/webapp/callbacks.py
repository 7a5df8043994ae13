"""The app's callbacks. Every callback catches the library's `TwistbeamError` (user-fixable:
shown inline, one line naming field, value and rule) and any other exception (shown as an
internal error, logged with its traceback): the server never dies and the page never shows a
traceback."""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from dash import ALL, Dash, Input, Output, State, ctx, dcc, no_update
from dash.exceptions import PreventUpdate

from twistbeam.design import VARIABLES, Design, DesignError
from twistbeam.errors import TwistbeamError
from twistbeam.suspension.template import SuspensionTemplate
from twistbeam.webapp import figures, tables
from twistbeam.webapp.engine import DesignEngine
from twistbeam.webapp.exports import export
from twistbeam.webapp.jobs import FINAL_STATES, JobStore, OptimiseParams, VerifyParams
from twistbeam.webapp.shapes import exaggerate, suspension_shape
from twistbeam.webapp.variables import VariableSpec, design_from_display, display_values
from twistbeam.webapp.vehicle import VehicleChoice

log = logging.getLogger("twistbeam.webapp")
SLIDER = {"type": "var-slider", "name": ALL}
INPUT = {"type": "var-input", "name": ALL}


def _field_of(message: str, names: Sequence[str]) -> str | None:
    """The variable a DesignError message starts with ('T = 9 mm: rule ...')."""
    head = message.split("=", 1)[0].strip()
    return head if head in names else None


def vehicle_text(t: SuspensionTemplate) -> str:
    return (f"{t.name}: track {t.track * 1e3:.0f} mm, beam {t.beam_length * 1e3:.0f} mm at "
            f"x = {t.beam_origin[0] * 1e3:.0f} mm")


def _write_upload(contents: str, filename: str, folder: Path) -> Path:
    """Write one uploaded file (Dash's base64 data URL) under `folder`, name sanitised."""
    import base64
    import re

    from twistbeam.io import atomic_write_bytes

    name = Path(str(filename or "vehicle.json")).name
    try:
        raw = base64.b64decode(str(contents).split(",", 1)[1])
    except (IndexError, ValueError):
        raise DesignError(f"file = {name!r}: rule 'a readable upload'") from None
    safe = re.sub(r"[^A-Za-z0-9_.-]", "_", Path(name).stem)[:60] or "vehicle"
    path = folder / f"{safe}{Path(name).suffix.lower()}"
    atomic_write_bytes(path, raw)
    return path


def save_upload(contents: Sequence[str], filenames: Sequence[str],
                folder: Path) -> VehicleChoice:
    """The vehicle of an upload: one vehicle file (.json / .toml), or a hardpoint table (.csv)
    with its properties (.toml), built into a vehicle file (`twistbeam.vehicle.hardpoints`)
    beside them. The vehicle's own surrogate does not travel with an upload: the shipped
    surrogate is used, and refused if it does not fit the beam."""
    names = [Path(str(f)).name for f in filenames]
    suffixes = sorted(Path(n).suffix.lower() for n in names)
    if suffixes not in ([".json"], [".toml"], [".csv", ".toml"]):
        raise DesignError(f"files = {names}: rule 'one vehicle file (.json / .toml), or a "
                          "hardpoint table (.csv) and its properties (.toml)'")
    paths = [_write_upload(c, n, folder) for c, n in zip(contents, names, strict=True)]
    if len(paths) == 1:
        return VehicleChoice(vehicle_file=str(paths[0]))
    from twistbeam.vehicle.hardpoints import load_hardpoints

    csv = next(p for p in paths if p.suffix == ".csv")
    props = next(p for p in paths if p.suffix == ".toml")
    t = load_hardpoints(csv, props)
    out = csv.with_name(csv.stem + "_vehicle.json")
    t.save(out)
    return VehicleChoice(vehicle_file=str(out))


def _internal(e: Exception) -> str:
    log.exception("internal error in a callback")
    return f"internal error: {type(e).__name__}: {e} (details in the server log)"


def register(app: Dash, engine: DesignEngine, specs: Sequence[VariableSpec],
             store: JobStore, vehicle: VehicleChoice) -> None:
    names = [s.name for s in specs]
    # the vehicle the jobs use: replaced (not mutated) when another vehicle is loaded
    state = {"vehicle": vehicle}

    def fmt_inputs(vals: Sequence[float]) -> list[str]:
        return [f"{v:.{max(2, s.decimals)}f}" for v, s in zip(vals, specs, strict=True)]

    def same_as_current(slider_vals: Sequence[float], current: dict | None) -> bool:
        """The sliders show the current design to within half a step (a slider snapping a
        loaded or typed value to its step reports it back: keep the exact design)."""
        if not current or any(v is None for v in slider_vals):
            return False
        shown = display_values(Design(*current["design_m"]), specs)
        return all(abs(float(a) - b) <= 0.5 * s.step + 1e-9
                   for a, b, s in zip(slider_vals, shown, specs, strict=True))

    # -- tabs: show one page, keep all mounted (in the browser, no server round trip) -------
    app.clientside_callback(
        "function(tab) { return ['design', 'optimise', 'verify'].map("
        "t => t === tab ? 'design' : 'design hidden'); }",
        Output("page-design", "className"), Output("page-optimise", "className"),
        Output("page-verify", "className"), Input("tabs", "value"))

    # -- design view -------------------------------------------------------------------------
    @app.callback(
        Output(SLIDER, "value"), Output(INPUT, "value"), Output(INPUT, "className"),
        Output("design-message", "children"), Output("design-message", "className"),
        Output("section-graph", "figure"), Output("suspension-graph", "figure"),
        Output("kc-graph", "figure"), Output("responses", "children"),
        Output("current-design", "data"),
        Input(SLIDER, "value"), Input(INPUT, "value"), Input("stroke-slider", "value"),
        Input("stroke-mode", "value"), Input("stroke-scale", "value"),
        Input("load-design", "data"),
        Input("baseline-button", "n_clicks"), Input("vehicle-info", "children"),
        State("current-design", "data"),
    )
    def update_design(slider_vals, input_vals, stroke_mm, mode, scale, loaded, _reset,
                      _vehicle, current):
        base = engine.baseline
        trig = ctx.triggered_id
        ok_class = ["var-input"] * len(specs)
        keep = [no_update] * len(specs)  # a wildcard output needs one entry per component
        sliders_out, inputs_out = keep, keep
        try:
            if isinstance(trig, dict) and trig.get("type") == "var-input":
                values = list(input_vals)
                d = design_from_display(values, engine.space, specs)
                sliders_out = display_values(d, specs)
            elif trig == "load-design" and loaded:
                d = engine.space.from_normalised(loaded["u"])
                vals = display_values(d, specs)
                sliders_out, inputs_out = vals, fmt_inputs(vals)
            elif trig == "baseline-button":
                d = engine.space.baseline()
                vals = display_values(d, specs)
                sliders_out, inputs_out = vals, fmt_inputs(vals)
            elif trig in ("stroke-slider", "stroke-mode", "stroke-scale",
                          "vehicle-info") and current:
                d = Design(*current["design_m"])
            elif isinstance(trig, dict) and same_as_current(slider_vals, current):
                raise PreventUpdate
            else:  # a slider moved, or the first call of the page
                d = design_from_display(list(slider_vals), engine.space, specs)
                inputs_out = fmt_inputs(slider_vals)
            res = engine.evaluate(d)
            stroke = float(stroke_mm or 0.0) * 1e-3
            pose = engine.pose(res, stroke, mode or "opposite")
            shape = suspension_shape(engine.template, d, res.beam, pose)
            ref = suspension_shape(engine.template, d, res.beam)
            k = float(scale or 1)
            shape = exaggerate(shape, ref, k)
            h = res.beam.hinges[len(res.beam.hinges) // 2].point
            sec = figures.section_figure(d, base.design, (h[0], h[2]))
            sus = figures.suspension_figure(
                shape, ref, f"suspension at {mode} stroke {stroke * 1e3:+.0f} mm "
                + ("(true scale)" if k == 1 else f"(displacements x {k:g})"))
            kc = figures.kc_figure([("baseline", base.stroke, figures.BASE_COLOUR, "dash"),
                                    ("design", res.stroke, figures.DESIGN_COLOUR, "solid")],
                                   stroke_mark=stroke)
            table = tables.responses_table(res.responses, base.responses)
            mm = d.as_mm()
            msg = "design " + ", ".join(f"{n} {mm[n]:.2f}" for n in names) + " mm"
            return (sliders_out, inputs_out, ok_class, msg, "message ok", sec, sus, kc, table,
                    {"design_m": d.as_array().tolist()})
        except TwistbeamError as e:
            bad = _field_of(str(e), names)
            classes = ["var-input invalid" if n == bad else "var-input" for n in names]
            return (keep, keep, classes, f"not evaluated: {e}", "message error",
                    no_update, no_update, no_update, no_update, no_update)
        except PreventUpdate:
            raise
        except Exception as e:
            return (keep, keep, ok_class, _internal(e), "message error",
                    no_update, no_update, no_update, no_update, no_update)

    @app.callback(Output("download", "data"), Output("design-message", "children",
                                                     allow_duplicate=True),
                  Input("export-design", "n_clicks"), Input("export-beam", "n_clicks"),
                  Input("export-adm", "n_clicks"), Input("export-kc", "n_clicks"),
                  State("current-design", "data"), prevent_initial_call=True)
    def download(_a, _b, _c, _d, current):
        if not current or not ctx.triggered_id:
            raise PreventUpdate
        kind = str(ctx.triggered_id).removeprefix("export-")
        try:
            res = engine.evaluate(Design(*current["design_m"]))
            f = export(kind, res, engine.template, name="twistbeam_design")
            return dcc.send_string(f.content, f.filename, type=f.mime), f"exported {f.filename}"
        except TwistbeamError as e:
            return no_update, f"not exported: {e}"
        except Exception as e:
            return no_update, _internal(e)

    @app.callback(Output("vehicle-info", "children"), Output("vehicle-message", "children"),
                  Output("vehicle-message", "className"), Output("model-name", "children"),
                  Input("vehicle-upload", "contents"), State("vehicle-upload", "filename"),
                  prevent_initial_call=True)
    def load_vehicle_file(contents, filename):
        """A vehicle file from the browser: checked, its surrogate checked against its beam
        (refused with the library's message), then used by the design view and new jobs."""
        try:
            choice = save_upload(list(contents or []), list(filename or []),
                                 store.root.parent / "vehicles")
            sur = choice.surrogate()
            template = choice.template()
            name = (f"surrogate {Path(choice.surrogate_file).name}" if choice.surrogate_file
                    else "shipped surrogate") + f", vehicle '{template.name}'"
            engine.switch(template, sur.predict, name)
            state["vehicle"] = choice
            return (vehicle_text(template), f"loaded {', '.join(filename)}", "message ok",
                    f"beam model: {name}")
        except TwistbeamError as e:
            files = ", ".join(str(f) for f in (filename or []))
            return no_update, f"not loaded ({files}): {e}", "message error", no_update
        except Exception as e:
            return no_update, _internal(e), "message error", no_update

    # -- jobs (optimise and verify share the progress / list machinery) ----------------------
    def job_options(kind: str) -> list[dict]:
        out = []
        for spec in store.jobs(kind):  # type: ignore[arg-type]
            st = store.status(spec.id)
            if spec.optimise is not None:
                o = spec.optimise
                what = f"{o.case}, {o.pop_size} x {o.n_gen}"
            else:
                v = spec.verify
                what = ("design " + ", ".join(f"{x * 1e3:.1f}" for x in v.design_m) + " mm, "
                        + v.fe_level) if v else ""
            out.append({"label": f"{spec.created[:19]} {what} [{st.state}]", "value": spec.id})
        return out

    @app.callback(Output("opt-job", "options"), Output("opt-job", "value"),
                  Output("verify-job", "options"), Output("verify-job", "value"),
                  Input("tabs", "value"), State("opt-job", "value"),
                  State("verify-job", "value"))
    def list_jobs(_tab, opt_value, ver_value):
        oo, vo = job_options("optimise"), job_options("verify")
        return (oo, opt_value or (oo[0]["value"] if oo else None),
                vo, ver_value or (vo[0]["value"] if vo else None))

    @app.callback(Output("opt-job", "options", allow_duplicate=True),
                  Output("opt-job", "value", allow_duplicate=True),
                  Output("opt-message", "children"),
                  Input("opt-run", "n_clicks"), State("opt-case", "value"),
                  State("opt-pop", "value"), State("opt-gen", "value"),
                  State("opt-seed", "value"), prevent_initial_call=True)
    def run_optimisation(_n, case, pop, gen, seed):
        from pydantic import ValidationError

        from twistbeam.io import format_validation_error

        try:
            for field, v in (("population", pop), ("generations", gen), ("seed", seed)):
                if v is None:
                    raise DesignError(f"{field} = (empty): rule 'a whole number'")
            params = OptimiseParams(case=case, pop_size=pop, n_gen=gen, seed=seed,
                                    vehicle=state["vehicle"])
            job = store.submit("optimise", params)
            return job_options("optimise"), job, ""
        except ValidationError as e:
            return no_update, no_update, format_validation_error("optimisation", e)
        except TwistbeamError as e:
            return no_update, no_update, str(e)
        except Exception as e:
            return no_update, no_update, _internal(e)

    @app.callback(Output("verify-job", "options", allow_duplicate=True),
                  Output("verify-job", "value", allow_duplicate=True),
                  Output("verify-message", "children"),
                  Input("verify-run", "n_clicks"), State("verify-level", "value"),
                  State("current-design", "data"), prevent_initial_call=True)
    def run_verification(_n, level, current):
        try:
            if not current:
                raise DesignError("design: rule 'a feasible design in the Design tab'")
            job = store.submit("verify", VerifyParams(design_m=current["design_m"],
                                                      fe_level=level,
                                                      vehicle=state["vehicle"]))
            return job_options("verify"), job, ""
        except TwistbeamError as e:
            return no_update, no_update, str(e)
        except Exception as e:
            return no_update, no_update, _internal(e)

    for prefix in ("opt", "verify"):
        @app.callback(Output(f"{prefix}-status", "children", allow_duplicate=True),
                      Input(f"{prefix}-cancel", "n_clicks"), State(f"{prefix}-job", "value"),
                      prevent_initial_call=True)
        def cancel(_n, job):
            if not job:
                raise PreventUpdate
            try:
                st = store.cancel(job)
                return f"{st.state}: {st.message}"
            except TwistbeamError as e:
                return str(e)

        @app.callback(Output(f"{prefix}-poll", "disabled"),
                      Input(f"{prefix}-job", "value"), Input(f"{prefix}-run", "n_clicks"))
        def start_poll(job, _n):
            return not job

    @app.callback(Output("opt-bar", "style"), Output("opt-status", "children"),
                  Output("pareto-graph", "figure"), Output("picks", "children"),
                  Output("opt-poll", "disabled", allow_duplicate=True),
                  Input("opt-poll", "n_intervals"), Input("opt-job", "value"),
                  prevent_initial_call="initial_duplicate")
    def poll_optimisation(_n, job):
        if not job:
            return ({"width": "0%"}, "no optimisation yet",
                    figures.empty_figure("run an optimisation"), "", True)
        try:
            st = store.status(job)
            spec = store.spec(job)
            title = (f"case '{spec.optimise.case}', population {spec.optimise.pop_size} x "
                     f"{spec.optimise.n_gen} generations" if spec.optimise else job)
            if st.state == "done":
                r = store.result(job) or {}
                fig = figures.pareto_figure(r["population"], r["front"], r["picks"],
                                            r["baseline"], title)
                picks = tables.picks_table(r["pick_table"], VARIABLES)
                text = (f"done: {r['n_evaluations']} evaluations, NSGA-II "
                        f"{r['ga_time_s']:.1f} s; click a point to load it")
                return {"width": "100%"}, text, fig, picks, True
            p = store.progress(job)
            fig = (figures.pareto_figure(p.population, p.front, {}, None, title)
                   if p.population else figures.empty_figure(p.text or "starting ..."))
            final = st.state in FINAL_STATES
            text = f"{st.state}: {st.message}" if final else (p.text or st.state)
            return ({"width": f"{100 * p.fraction:.0f}%"}, text, fig,
                    "" if not final else no_update, final)
        except TwistbeamError as e:
            return no_update, str(e), no_update, no_update, True
        except Exception as e:
            return no_update, _internal(e), no_update, no_update, True

    @app.callback(Output("load-design", "data"), Output("tabs", "value"),
                  Input("pareto-graph", "clickData"), prevent_initial_call=True)
    def load_from_pareto(click):
        try:
            u = click["points"][0]["customdata"]
            if not isinstance(u, list) or len(u) != len(VARIABLES) or not all(
                    isinstance(x, int | float) and math.isfinite(x) for x in u):
                raise PreventUpdate
        except (KeyError, IndexError, TypeError):
            raise PreventUpdate from None
        return {"u": [float(x) for x in np.clip(u, -1.0, 1.0)]}, "design"

    @app.callback(Output("verify-design", "children"), Input("current-design", "data"))
    def show_verify_design(current):
        if not current:
            return "no feasible design in the Design tab"
        return "design: " + ", ".join(f"{n} {x * 1e3:.2f}" for n, x in
                                      zip(VARIABLES, current["design_m"], strict=True)) + " mm"

    @app.callback(Output("verify-bar", "style"), Output("verify-status", "children"),
                  Output("verify-graph", "figure"), Output("verify-compare", "children"),
                  Output("verify-poll", "disabled", allow_duplicate=True),
                  Input("verify-poll", "n_intervals"), Input("verify-job", "value"),
                  prevent_initial_call="initial_duplicate")
    def poll_verification(_n, job):
        if not job:
            return ({"width": "0%"}, "no verification yet",
                    figures.empty_figure("run an FE verification"), "", True)
        try:
            st = store.status(job)
            if st.state == "done":
                r = store.result(job) or {}
                fig = figures.verify_figure(r["fe"]["curves"], r["model"]["curves"],
                                            r["beam_model"])
                tab = tables.compare_table(r["fe"]["responses"], r["model"]["responses"],
                                           r["beam_model"])
                return {"width": "100%"}, f"done ({r['fe_level']} FE)", fig, tab, True
            p = store.progress(job)
            final = st.state in FINAL_STATES
            text = f"{st.state}: {st.message}" if final else (p.text or st.state)
            return ({"width": f"{100 * p.fraction:.0f}%"}, text,
                    figures.empty_figure(text), "", final)
        except TwistbeamError as e:
            return no_update, str(e), no_update, no_update, True
        except Exception as e:
            return no_update, _internal(e), no_update, no_update, True



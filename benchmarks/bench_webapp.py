"""Web app latency in the browser: a slider released -> the design view updated.

A real `twistbeam app` server (subprocess, shipped surrogate) and the system Chromium
(Playwright, headless). Each of `changes` slider releases (cycling over the four section
sliders, every release at a new position so no result comes from the engine's cache) is timed
in the page: from the `pointerup` that commits the slider until the page is done with it
(`slider_change`: every request answered, the responses table changed, every plot the answer
updates drawn - `plotly_afterplot` of a redraw, or the next frame after an in-place
`Plotly.animate` - whichever is last). Also the server round trip of each update (Resource
Timing of the first `_dash-update-component` request after the release) and the time spent
inside Plotly's calls.
Goals (issue 27, docs/webapp.md): median <= 100 ms; first page load to the responses table
<= 1.5 s.
"""

from __future__ import annotations

import os
import statistics
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

GRAPHS = ("section-graph", "suspension-graph", "kc-graph")

INSTALL = """(ids) => {
  window.__tb = {t0: null, done: {}, reacted: {}, table: null, last: 0};
  document.addEventListener('pointerup', () => {
    window.__tb.t0 = performance.now(); window.__tb.done = {}; window.__tb.plotly = 0;
    window.__tb.requests = []; window.__tb.plotlyBy = {}; window.__tb.reacted = {};
    window.__tb.table = null; window.__tb.last = window.__tb.t0;
  }, true);
  // the responses table's last change (its cells' text) after the release
  new MutationObserver(() => {
    if (window.__tb.t0 !== null) {
      window.__tb.table = performance.now(); window.__tb.last = window.__tb.table;
    }
  }).observe(document.getElementById('responses'),
             {subtree: true, childList: true, characterData: true});
  for (const id of ids) {
    const gd = document.querySelector('#' + id + ' .js-plotly-plot');
    gd.on('plotly_afterplot', () => {
      if (window.__tb.t0 !== null) {
        window.__tb.done[id] = performance.now(); window.__tb.last = window.__tb.done[id];
      }
    });
  }
  // time spent inside Plotly's redraw calls (synchronous part; the rest is Dash's renderer,
  // the network and the browser's paint)
  window.__tb.plotly = 0; window.__tb.plotlyBy = {};
  for (const fn of ['react', 'newPlot', 'animate']) {
    const orig = window.Plotly[fn];
    window.Plotly[fn] = function(...args) {
      const t = performance.now();
      const out = orig.apply(this, args);  // the drawing runs synchronously inside
      const dt = performance.now() - t;
      window.__tb.plotly += dt;
      const gd = typeof args[0] === 'string' ? document.getElementById(args[0]) : args[0];
      let el = gd;  // the dcc.Graph: the first element up from Plotly's div with an id
      while (el && !el.id) el = el.parentElement;
      const id = el ? el.id : '?';
      window.__tb.reacted[id] = true;
      if (fn === 'animate') {
        // an in-place update (the app's live 2-D plots) fires no plotly_afterplot: done
        // when its promise has resolved and the next frame is painted
        Promise.resolve(out).then(() => requestAnimationFrame(() => {
          if (window.__tb.t0 !== null) {
            window.__tb.done[id] = performance.now(); window.__tb.last = window.__tb.done[id];
          }
        }));
      }
      window.__tb.plotlyBy[id] = (window.__tb.plotlyBy[id] || 0) + dt;
      return out;
    };
  }
  // every callback request: the callback it serves, when it was sent and answered, bytes
  window.__tb.requests = [];
  const fetch0 = window.fetch;
  window.fetch = function(url, init) {
    const t = performance.now();
    let output = '';
    try { output = JSON.parse(init.body).output; } catch (e) { output = String(url); }
    const rec = {output: output, t0: t, t1: null, bytes: null};  // counted when sent
    window.__tb.requests.push(rec);
    return fetch0.apply(this, arguments).then(r => {
      rec.t1 = performance.now();
      rec.bytes = Number(r.headers.get('content-length') || 0);
      return r;
    });
  };
  performance.clearResourceTimings();
  performance.setResourceTimingBufferSize(10000);
}"""


def _load() -> float:
    return round(os.getloadavg()[0], 2)


RESPONSES_SHOWN = ("() => { const e = document.querySelector('#resp-beam_mass_kg');"
                   " return e !== null && e.innerText.trim().length > 0; }")
PLOTS_DRAWN = ("ids => ids.every(id => document.querySelector("
               "'#' + id + ' .js-plotly-plot .main-svg') !== null)")


def first_load(page, url: str) -> tuple[float, float]:
    """Seconds from navigating to `url` to the responses table showing the baseline's values,
    and to every plot of the design view drawn (a new tab: its own session)."""
    import time

    t0 = time.perf_counter()
    page.goto(url)
    page.wait_for_function(RESPONSES_SHOWN, timeout=120_000)
    t_resp = time.perf_counter() - t0
    page.wait_for_function(PLOTS_DRAWN, arg=list(GRAPHS), timeout=120_000)
    return t_resp, time.perf_counter() - t0


NAMES = ("T", "L_upper", "R", "L_lower")


#: the page is done with a change when, for this long, nothing more happened after the
#: request was answered (no plot redrawn, no cell of the table changed) [ms]
QUIET_MS = 120
DONE = """ids => { const tb = window.__tb;
  if (tb.requests.length === 0 || tb.requests.some(r => r.t1 === null)) return false;
  if (tb.table === null) return false;
  for (const id of Object.keys(tb.reacted)) if (tb.done[id] === undefined) return false;
  return performance.now() - tb.last > QUIET; }""".replace("QUIET", str(QUIET_MS))


def slider_change(page, i: int, settle_ms: int = 150) -> tuple[float, list[dict]]:
    """Release the `i`-th section slider of the cycle at a new position (every release
    somewhere else, so no result comes from a cache); wait until the page is done with it
    (`DONE`: every request answered, the responses table changed, every plot the answer
    redraws redrawn, then `QUIET_MS` without anything more) and `settle_ms` more. Returns the
    latency [ms] (pointerup to the last plot redrawn or table cell changed, whichever is
    later) and the callback requests the release made by then (output, sent [ms from the
    release], duration [ms, None if not answered yet], bytes). Which plots were redrawn:
    ``window.__tb.reacted``."""
    name = NAMES[i % len(NAMES)]
    track = page.locator(f'[id=\'{{"name":"{name}","type":"var-slider"}}\'] '
                         ".dash-slider-track")
    box = track.bounding_box()
    frac = 0.08 + 0.84 * ((i * 0.37) % 1.0)
    before = page.locator("#responses-table").inner_text()
    page.mouse.click(box["x"] + frac * box["width"], box["y"] + box["height"] / 2)
    page.wait_for_function(DONE, arg=list(GRAPHS), timeout=20_000, polling=20)
    t = float(page.evaluate("() => Math.max(window.__tb.table,"
                            " ...Object.values(window.__tb.done)) - window.__tb.t0"))
    if page.locator("#responses-table").inner_text() == before:
        raise RuntimeError(f"change {i}: the responses did not change")
    page.wait_for_timeout(settle_ms)
    reqs = page.evaluate("() => window.__tb.requests.map(r => ({output: r.output,"
                         " duration: r.t1 === null ? null : r.t1 - r.t0,"
                         " sent: r.t0 - window.__tb.t0, bytes: r.bytes}))")
    return t, reqs


def parts(page) -> dict[str, float]:
    """Of the last change: ms from the release to the table's last change and to each plot
    drawn (`slider_change`)."""
    return page.evaluate("() => { const tb = window.__tb, out = {table: tb.table - tb.t0};"
                         " for (const [k, v] of Object.entries(tb.done)) out[k] = v - tb.t0;"
                         " return out; }")


def numbers_and_2d(p: dict[str, float]) -> float:
    """ms to the numbers and 2-D plots of a change (`parts`): the table, section, K&C."""
    return max(v for k, v in p.items() if k != "suspension-graph")


def run(changes: int = 20, exudyn_changes: int = 8) -> dict:
    """The chain solver's figures (`measure`), and the median latency of `exudyn_changes`
    changes of an app on the Exudyn reference (`twistbeam app --solver exudyn`, the same
    page and responses to 1e-6): their ratio, as the chain solver's benchmark gives it for
    the evaluation."""
    out = measure(changes)
    if "skipped" in out or exudyn_changes <= 0:
        return out
    ref = measure(exudyn_changes, solver="exudyn")
    out["exudyn_latency_median_ms"] = ref["latency_median_ms"]
    out["exudyn_latency_table_2d_median_ms"] = ref["latency_table_2d_median_ms"]
    out["exudyn_update_request_median_ms"] = ref["update_request_median_ms"]
    out["latency_ratio_exudyn_over_chain"] = round(
        ref["latency_median_ms"] / out["latency_median_ms"], 2)
    return out


def measure(changes: int = 20, solver: str = "chain") -> dict:
    """First loads and the slider's latency over `changes` releases of an app whose K&C runs
    on `solver`."""
    from tests.webapp_server import app_server, browser_missing, chromium_page

    why = browser_missing()
    if why:
        return {"skipped": why}
    load0 = _load()
    lat, rtt, lat2d = [], [], []
    plotly: list[float] = []
    with tempfile.TemporaryDirectory() as tmp, \
            app_server(Path(tmp), args=("--solver", solver)) as (url, _), \
            chromium_page() as page:
        # the server has started (its port answers); the first tab, then a second one
        tabs = [page.context.new_page(), page.context.new_page()]
        first = first_load(tabs[0], url)
        second = first_load(tabs[1], url)
        load_first = _load()
        # the changes are measured in the one tab in front, as a user works: a tab in the
        # background gets no animation frames (Chromium throttles them), and the live plots'
        # in-place updates are drawn in one (with the two load tabs left open in front, every
        # change measured ~1.5 s: the throttle, not the page)
        for tab in tabs:
            tab.close()
        page.bring_to_front()
        page.goto(url)
        page.wait_for_selector("#resp-beam_mass_kg", timeout=60_000)
        page.wait_for_function("ids => ids.every(id => document.querySelector("
                               "'#' + id + ' .js-plotly-plot') !== null)", arg=list(GRAPHS),
                               timeout=60_000)
        page.wait_for_timeout(1000)
        page.evaluate(INSTALL, list(GRAPHS))
        for i in range(changes + 1):  # the first change warms up the browser and server
            t, _ = slider_change(page, i)
            if i > 0:
                lat.append(t)
                lat2d.append(numbers_and_2d(parts(page)))
                plotly.append(float(page.evaluate("() => window.__tb.plotly")))
                # the design update is the first request after the release (the others,
                # e.g. the Verify tab's design line, follow once it has answered)
                rtt.append(float(page.evaluate(
                    "() => performance.getEntriesByType('resource')"
                    ".filter(e => e.name.includes('_dash-update-component')"
                    " && e.startTime >= window.__tb.t0)"
                    ".sort((a, b) => a.startTime - b.startTime)[0].duration")))
            page.wait_for_timeout(150)
    lat.sort()
    return {
        "changes": changes,
        "latency_median_ms": round(statistics.median(lat), 1),
        "latency_p90_ms": round(lat[int(0.9 * (len(lat) - 1))], 1),
        # the numbers (table) and 2-D plots only: the 3-D view is drawn after them
        "latency_table_2d_median_ms": round(statistics.median(lat2d), 1),
        "latency_max_ms": round(max(lat), 1),
        "latency_min_ms": round(min(lat), 1),
        "update_request_median_ms": round(statistics.median(rtt), 1) if rtt else None,
        "plotly_redraw_median_ms": round(statistics.median(plotly), 1),
        "goal_median_ms": 100.0,
        "goal_met": statistics.median(lat) <= 100.0,
        # the page's first load in a new tab of a started server, to the responses table
        # (goal <= 1.5 s, issue 27) and to every plot drawn; then a second tab
        "first_load_s": round(first[0], 2), "first_load_plots_s": round(first[1], 2),
        "second_load_s": round(second[0], 2), "second_load_plots_s": round(second[1], 2),
        "first_load_goal_s": 1.5, "load_average_after_first_loads": load_first,
        # other processes share the cores: the 1-minute load average before and after
        "load_average_1min": [load0, _load()], "cores": os.cpu_count(),
        "browser": "system Chromium, headless, --disable-gpu (software WebGL for the 3-D view)",
    }


if __name__ == "__main__":
    import json

    print(json.dumps(run(), indent=2))

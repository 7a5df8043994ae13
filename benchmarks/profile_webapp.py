"""Where a slider change's time goes in the browser: a CPU profile of the page's main thread
(Chrome DevTools Protocol `Profiler`, 100 us sampling) over `changes` slider releases, self
time grouped by script (Plotly, Dash's renderer, React, the rest) and the heaviest functions;
plus the page's own counters (`Performance.getMetrics`: script, layout, style, task time) and
the requests each release makes (Resource Timing: path, duration, bytes received).

    python benchmarks/profile_webapp.py [--changes 10] [--root PATH] [--dev-bundles]

`--root`: the source tree whose `twistbeam app` is profiled (default: this one; e.g. a
`git archive` of an older commit, to compare). Prints JSON. The machine's load average is
in the output: the figures are wall time of a shared machine, compare them in one run.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from benchmarks.bench_webapp import GRAPHS, INSTALL, PLOTS_DRAWN, slider_change  # noqa: E402

METRICS = ("ScriptDuration", "LayoutDuration", "RecalcStyleDuration", "TaskDuration")


def _bucket(url: str) -> str:
    u = url.lower()
    for key in ("plotly", "dash_renderer", "react-dom", "react"):
        if key in u:
            return key
    if "dash" in u:
        return "dash components"
    return "other" if u else "(native / gc / idle)"


def profile(changes: int = 10, root: Path = ROOT, dev_bundles: bool = False) -> dict:
    from tests.webapp_server import app_server, browser_missing, chromium_page

    why = browser_missing()
    if why:
        return {"skipped": why}
    load0 = os.getloadavg()[0]
    # Dash's unminified scripts (readable function names; React's development build is
    # slower, so only for finding where the time goes, not for the figures)
    env = {"DASH_SERVE_DEV_BUNDLES": "true"} if dev_bundles else {}
    with tempfile.TemporaryDirectory() as tmp, app_server(
            Path(tmp), root=root, env=env) as (url, _), \
            chromium_page() as page:
        page.goto(url)
        page.wait_for_selector("#resp-beam_mass_kg", timeout=60_000)
        page.wait_for_function(PLOTS_DRAWN, arg=list(GRAPHS), timeout=120_000)
        page.wait_for_timeout(1500)
        page.evaluate(INSTALL, list(GRAPHS))
        cdp = page.context.new_cdp_session(page)
        cdp.send("Performance.enable")
        cdp.send("Profiler.enable")
        cdp.send("Profiler.setSamplingInterval", {"interval": 100})
        slider_change(page, 0)  # warm-up
        page.wait_for_timeout(300)
        before = {m["name"]: m["value"] for m in cdp.send("Performance.getMetrics")["metrics"]}
        cdp.send("Profiler.start")
        lat, requests = [], []
        by_graph: dict[str, list[float]] = defaultdict(list)
        for i in range(1, changes + 1):
            t, reqs = slider_change(page, i)
            lat.append(t)
            requests.append(reqs)
            for k, v in page.evaluate("() => window.__tb.plotlyBy").items():
                by_graph[k].append(v)
            page.wait_for_timeout(300)
        prof = cdp.send("Profiler.stop")["profile"]
        after = {m["name"]: m["value"] for m in cdp.send("Performance.getMetrics")["metrics"]}
    # self time per node: samples x their intervals
    dt = defaultdict(float)
    for node_id, delta in zip(prof["samples"], prof["timeDeltas"], strict=True):
        dt[node_id] += delta / 1e3  # us -> ms
    by_bucket: dict[str, float] = defaultdict(float)
    by_fn: dict[tuple[str, str], float] = defaultdict(float)
    for n in prof["nodes"]:
        cf = n["callFrame"]
        ms = dt.get(n["id"], 0.0)
        if cf["functionName"] == "(idle)":
            continue
        by_bucket[_bucket(cf["url"])] += ms
        where = cf["url"].rsplit("/", 1)[-1].split("?")[0]
        by_fn[(f"{cf['functionName'] or '(anonymous)'} {where}:{cf['lineNumber'] + 1}",
               _bucket(cf["url"]))] += ms
    per = 1.0 / changes
    top = sorted(by_fn.items(), key=lambda kv: -kv[1])[:25]
    paths: dict[str, list[float]] = defaultdict(list)
    sizes: dict[str, list[float]] = defaultdict(list)
    for reqs in requests:
        for r in reqs:
            if r["duration"] is not None:
                paths[r["output"]].append(r["duration"])
                sizes[r["output"]].append(r["bytes"])
    return {
        "root": str(root), "changes": changes,
        "latency_median_ms": round(statistics.median(lat), 1),
        "main_thread_ms_per_change": {k: round(v * per, 1) for k, v in
                                      sorted(by_bucket.items(), key=lambda kv: -kv[1])},
        "top_functions_ms_per_change": [[f"{fn} [{b}]", round(ms * per, 2)]
                                        for (fn, b), ms in top],
        "plotly_redraw_median_ms": {k: round(statistics.median(v), 1)
                                    for k, v in by_graph.items()},
        "page_metrics_ms_per_change": {m: round((after[m] - before[m]) * 1e3 * per, 1)
                                       for m in METRICS},
        "requests_per_change": round(sum(len(r) for r in requests) * per, 2),
        "request_median_ms": {k: round(statistics.median(v), 1) for k, v in paths.items()},
        "request_count": {k: len(v) for k, v in paths.items()},  # answered ones
        "response_kB_median": {k: round(statistics.median(v) / 1e3, 1)
                               for k, v in sizes.items()},
        "load_average_1min": [round(load0, 2), round(os.getloadavg()[0], 2)],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--changes", type=int, default=10)
    ap.add_argument("--root", type=Path, default=ROOT)
    ap.add_argument("--dev-bundles", action="store_true",
                    help="Dash's unminified scripts (names, not figures)")
    a = ap.parse_args()
    print(json.dumps(profile(a.changes, a.root.resolve(), a.dev_bundles), indent=2))


if __name__ == "__main__":
    main()

"""Slider -> plots latency of two source trees in one run: a reference tree's `twistbeam app`
(e.g. `git archive c50e558 | tar -x -C /tmp/ref`) and this one's, each its own server and
browser tab, slider releases alternating between them in blocks, so that both see the same
load of the shared machine. Per tree: the latency of each release (`bench_webapp`'s
measure: pointerup to the last plot redrawn), the time inside Plotly's redraw calls, the
callback requests per release and the answer of the design update, and the CPU time per
release of its server process and of the browser's processes (/proc: on a loaded machine
the work done, where wall time is the share of the cores it got); the median ratios.

    python benchmarks/ab_webapp.py /tmp/ref [--rounds 6] [--block 4] [-o OUT.json]

Prints JSON (and writes it to OUT.json); the 1-minute load average before and after.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
from contextlib import ExitStack
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from benchmarks.bench_webapp import (  # noqa: E402
    GRAPHS,
    INSTALL,
    PLOTS_DRAWN,
    numbers_and_2d,
    parts,
    slider_change,
)

TICK = os.sysconf("SC_CLK_TCK")


def _children() -> dict[int, list[int]]:
    kids: dict[int, list[int]] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            f = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        kids.setdefault(int(f[1]), []).append(int(stat.parent.name))
    return kids


def _tree(pid: int, kids: dict[int, list[int]]) -> list[int]:
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        out.append(p)
        todo += kids.get(p, [])
    return out


def cpu_seconds(pids: list[int]) -> float:
    """User + system CPU time [s] of the processes `pids` (those still running)."""
    total = 0
    for p in pids:
        try:
            f = Path(f"/proc/{p}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        total += int(f[11]) + int(f[12])  # utime, stime (fields 14, 15)
    return total / TICK


def cpu_of(servers: dict[str, int]) -> dict[str, float]:
    """CPU seconds of each server process and of this process's other descendants (the
    Playwright driver and the Chromium it started: browser, renderers, GPU process)."""
    kids = _children()
    out = {k: cpu_seconds(_tree(pid, kids)) for k, pid in servers.items()}
    mine = set(_tree(os.getpid(), kids)) - {os.getpid()}
    for pid in servers.values():
        mine -= set(_tree(pid, kids))
    out["browser"] = cpu_seconds(sorted(mine))
    return out


def _summary(lat: list[float], plotly: list[float], nreq: list[int],
             first: list[float], cpu_server: list[float], cpu_browser: list[float]) -> dict:
    return {"latency_median_ms": round(statistics.median(lat), 1),
            "cpu_server_ms_per_change": round(1e3 * statistics.median(cpu_server), 1),
            "cpu_browser_ms_per_change": round(1e3 * statistics.median(cpu_browser), 1),
            "latency_min_ms": round(min(lat), 1), "latency_max_ms": round(max(lat), 1),
            "plotly_redraw_median_ms": round(statistics.median(plotly), 1),
            "requests_per_change": round(statistics.mean(nreq), 2),
            "design_request_median_ms": round(statistics.median(first), 1),
            "changes": len(lat)}


def run(reference: Path, rounds: int = 6, block: int = 4) -> dict:
    from tests.webapp_server import app_server, browser_missing, chromium_page

    why = browser_missing()
    if why:
        return {"skipped": why}
    load0 = os.getloadavg()[0]
    trees = {"reference": reference.resolve(), "this": ROOT}
    res: dict[str, dict[str, list]] = {k: {"lat": [], "plotly": [], "nreq": [], "first": [],
                                           "cpu_server": [], "cpu_browser": [], "lat2d": []}
                                       for k in trees}
    servers: dict[str, int] = {}
    with ExitStack() as stack, chromium_page() as page0:
        pages = {}
        for k, root in trees.items():
            tmp = Path(stack.enter_context(tempfile.TemporaryDirectory()))
            url, proc = stack.enter_context(app_server(tmp, root=root))
            servers[k] = proc.pid
            p = page0.context.browser.new_context(viewport={"width": 1500, "height": 1250}
                                                  ).new_page()
            p.goto(url)
            p.wait_for_selector("#resp-beam_mass_kg", timeout=120_000)
            p.wait_for_function(PLOTS_DRAWN, arg=list(GRAPHS), timeout=120_000)
            p.wait_for_timeout(1500)
            p.evaluate(INSTALL, list(GRAPHS))
            slider_change(p, 0)  # warm-up: browser and server
            pages[k] = p
        i = 1
        for _ in range(rounds):
            for k, p in pages.items():
                p.bring_to_front()
                c0 = cpu_of(servers)
                for j in range(block):
                    t, reqs = slider_change(p, i + j)
                    r = res[k]
                    r["lat"].append(t)
                    r["lat2d"].append(numbers_and_2d(parts(p)))
                    r["plotly"].append(float(p.evaluate("() => window.__tb.plotly")))
                    r["nreq"].append(len(reqs))
                    r["first"].append(min(reqs, key=lambda q: q["sent"])["duration"])
                c1 = cpu_of(servers)
                # CPU per release of this tree's server and of the browser (the other tab
                # is idle meanwhile); each block includes the waits between its releases
                res[k]["cpu_server"].append((c1[k] - c0[k]) / block)
                res[k]["cpu_browser"].append((c1["browser"] - c0["browser"]) / block)
            i += block  # both trees see the same slider positions
    out = {k: {"tree": str(trees[k]), **_summary(
        v["lat"], v["plotly"], v["nreq"], v["first"], v["cpu_server"], v["cpu_browser"]),
        # to the numbers and the 2-D plots (the table, section, K&C) only
        "latency_table_2d_median_ms": round(statistics.median(v["lat2d"]), 1)}
        for k, v in res.items()}
    ref, new = out["reference"], out["this"]
    out["ratio_reference_over_this"] = {
        m: round(ref[m] / new[m], 2) for m in
        ("latency_median_ms", "latency_table_2d_median_ms", "plotly_redraw_median_ms",
         "design_request_median_ms",
         "cpu_server_ms_per_change", "cpu_browser_ms_per_change")}
    out["load_average_1min"] = [round(load0, 2), round(os.getloadavg()[0], 2)]
    out["cores"] = os.cpu_count()
    out["browser"] = "system Chromium, headless, --disable-gpu (software WebGL)"
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("reference", type=Path)
    ap.add_argument("--rounds", type=int, default=6)
    ap.add_argument("--block", type=int, default=4)
    ap.add_argument("-o", "--out", type=Path)
    a = ap.parse_args()
    out = run(a.reference, a.rounds, a.block)
    text = json.dumps(out, indent=2)
    if a.out:
        a.out.parent.mkdir(parents=True, exist_ok=True)
        a.out.write_text(text + "\n")
    print(text)


if __name__ == "__main__":
    main()

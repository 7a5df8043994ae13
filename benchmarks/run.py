"""Run every benchmark (benchmarks/bench_*.py) and write the figures, with the machine named.

Each bench module exposes `run() -> dict[str, object]` returning measured figures (wall times
in seconds, sizes, ratios measured in the same run). Results go to
benchmarks/results/<date>-<host>.json and .md.
"""

from __future__ import annotations

import datetime as _dt
import importlib.util
import json
import os
import platform
import socket
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from twistbeam import __version__  # noqa: E402
from twistbeam.io import atomic_write_json, atomic_write_text  # noqa: E402


def machine() -> dict[str, object]:
    cpu = platform.processor() or ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"host": socket.gethostname(), "cpu": cpu, "cores": os.cpu_count(),
            "python": platform.python_version(), "platform": platform.platform(),
            "twistbeam": __version__}


def main(argv: list[str]) -> int:
    only = set(argv)
    out: dict[str, object] = {"machine": machine(),
                              "date": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")}
    for path in sorted(HERE.glob("bench_*.py")):
        name = path.stem.removeprefix("bench_")
        if only and name not in only:
            continue
        spec = importlib.util.spec_from_file_location(path.stem, path)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        t0 = time.perf_counter()
        print(f"bench {name} ...", flush=True)
        figures = mod.run()
        figures["bench_wall_time_s"] = round(time.perf_counter() - t0, 3)
        out[name] = figures
        print(json.dumps(figures, indent=2), flush=True)
    stamp = _dt.datetime.now(_dt.UTC).strftime("%Y%m%d-%H%M%S")
    host = out["machine"]["host"]
    res = HERE / "results"
    atomic_write_json(res / f"{stamp}-{host}.json", out)
    atomic_write_json(res / "latest.json", out)
    md = [f"# Benchmarks {out['date']}", "", f"Machine: `{json.dumps(out['machine'])}`", ""]
    for k, v in out.items():
        if k in ("machine", "date"):
            continue
        md += [f"## {k}", "", "| figure | value |", "|---|---|"]
        md += [f"| {fk} | {fv} |" for fk, fv in v.items()]
        md.append("")
    atomic_write_text(res / "latest.md", "\n".join(md))
    print(f"wrote {res / 'latest.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))

"""Regression tests of issue 24 (hardening by construction): one test per example class the
issue names - input destroyed, wrong units silently, output paths checked after the work,
physics checks not applied everywhere, unbounded work, cluster peers that are not schedulers,
misleading messages, interrupts. Each bad input must give one `error:` line naming field, value
and rule, exit status 2, no traceback, and no work started (the work function is replaced by
one that fails the test) and nothing overwritten.

The generated (Hypothesis) inputs, files, options and web-app requests, are in
tests/test_fuzz.py.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import threading
from pathlib import Path

import pytest
from typer.testing import CliRunner

from twistbeam.cli import COMMAND_MODULES
from twistbeam.cli.app import app
from twistbeam.errors import InputError, LimitError
from twistbeam.io import staged_folder
from twistbeam.limits import LIMITS, check_limit

for _m in COMMAND_MODULES:
    __import__(_m)

ROOT = Path(__file__).resolve().parents[1]
VEHICLES = ROOT / "twistbeam" / "data" / "vehicles"
ESTATE = VEHICLES / "midsize_estate.json"
runner = CliRunner()


def _cli(*args: object):
    return runner.invoke(app, [str(a) for a in args])


def refused(r, *needles: str) -> None:
    """Exit status 2, one 'error:' line, no traceback, and the message names the needles."""
    assert r.exit_code == 2, r.output
    assert "Traceback" not in r.output and "internal error" not in r.output, r.output
    assert r.output.count("error:") == 1, r.output
    for n in needles:
        assert n in r.output, (n, r.output)


def _estate() -> dict:
    return json.loads(ESTATE.read_text())


def _write(tmp_path: Path, d: dict, name: str = "car.json") -> Path:
    p = tmp_path / name
    p.write_text(json.dumps(d))
    return p


@pytest.fixture
def no_work(monkeypatch):
    """Replace every long computation a refused command could reach with a test failure."""
    def boom(*a, **k):
        raise AssertionError("work started before the input was refused")

    import importlib

    ident = importlib.import_module("twistbeam.lumped.identify")  # the package re-exports
    orun = importlib.import_module("twistbeam.optimise.run")  # functions of these names
    kc = importlib.import_module("twistbeam.suspension.kc")
    rig = importlib.import_module("twistbeam.suspension.rig")
    camp = importlib.import_module("twistbeam.surrogate.campaign")

    monkeypatch.setattr(rig, "run_suite", boom)
    monkeypatch.setattr(kc, "opposite_stroke", boom)
    monkeypatch.setattr(kc, "parallel_stroke", boom)
    monkeypatch.setattr(kc, "lateral_force", boom)
    monkeypatch.setattr(ident, "identify", boom)
    monkeypatch.setattr(orun, "run_optimisation", boom)
    monkeypatch.setattr(camp, "run_campaign", boom)


@pytest.fixture(scope="module")
def beam_file(tmp_path_factory) -> Path:
    """The estate's beam (beam theory on its 1350 mm beam), as a LumpedBeam file."""
    from twistbeam.design import DESIGN_SPACE
    from twistbeam.lumped.theory import theory_lumped_beam
    from twistbeam.vehicle import load_vehicle

    p = tmp_path_factory.mktemp("beam") / "beam.json"
    template = load_vehicle(ESTATE).beam_template()
    theory_lumped_beam(DESIGN_SPACE.baseline(), n=6, template=template).save(p)
    return p


# ---------------------------------------------------------------------------------------------
# input destroyed
# ---------------------------------------------------------------------------------------------


def test_vehicle_show_refuses_to_draw_over_its_input(tmp_path):
    car = _write(tmp_path, _estate())
    before = car.read_bytes()
    refused(_cli("vehicle", "show", car, "--png", car), "--png", "is the input file")
    assert car.read_bytes() == before  # still the vehicle file, not a PNG


# ---------------------------------------------------------------------------------------------
# wrong units, silently: a number is a number, in the file's unit, checked before conversion
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("where,value,needle", [
    (("left", "spring", "rate"), "32", "left.spring.rate = '32'"),
    (("left", "spring", "rate"), True, "left.spring.rate = True"),
    (("beam_length",), "1350", "beam_length = '1350'"),
    (("left", "spring", "rate"), float("inf"), "left.spring.rate = inf"),
    (("left", "wheel_centre"), [0.0, float("nan"), 0.0], "left.wheel_centre[1] = nan"),
])
def test_vehicle_numbers_are_strict_and_finite(tmp_path, no_work, beam_file, where, value,
                                               needle):
    d = _estate()
    d.pop("right")  # mirrored from the left: one change, not a mirror mismatch
    node = d
    for k in where[:-1]:
        node = node[k]
    node[where[-1]] = value
    car = _write(tmp_path, d)  # json.dumps writes inf / nan as Infinity / NaN
    rule = "finite" if isinstance(value, float | list) else "a number"
    refused(_cli("vehicle", "show", car, "--png", tmp_path / "v.png"), needle, rule)
    # the same loader in every command (kc here): refused before any K&C solve
    refused(_cli("kc", "--beam", beam_file, "--suspension", car, "-o", tmp_path / "kc"), needle)
    assert "None" not in _cli("vehicle", "show", car).output  # the value as given, not None


def test_vehicle_rate_in_its_unit_gives_the_right_roll_stiffness():
    """The shipped estate file's 32 N/mm reaches the model as 32 000 N/m (the one conversion)."""
    from twistbeam.vehicle import load_vehicle

    t = load_vehicle(ESTATE)
    assert t.left.spring.rate == 32_000.0  # exact: 32 * 1e3 in binary is exact
    assert t.beam_length == pytest.approx(1.35, rel=1e-15)  # 1350 * 1e-3, one rounding


# ---------------------------------------------------------------------------------------------
# output paths checked before the work
# ---------------------------------------------------------------------------------------------


def test_output_paths_are_checked_before_any_work(tmp_path, no_work, beam_file):
    afile = tmp_path / "afile"
    afile.write_text("keep")
    refused(_cli("rig", "-o", "/proc/x"), "-o", "/proc")
    refused(_cli("rig", "-o", afile), "-o", "is a file")
    refused(_cli("app", "-o", afile), "-o", "is a file")
    refused(_cli("identify", "-o", tmp_path / "b.json", "--cache-dir", afile), "--cache-dir",
            "is a file")
    refused(_cli("kc", "--beam", beam_file, "-o", afile), "-o", "is a file")
    assert afile.read_text() == "keep"


def test_a_failed_report_leaves_no_part_of_it(tmp_path):
    """`staged_folder`: the files appear all at once, or none of them (an interrupt, a fault);
    the previous report stays."""
    out = tmp_path / "rig"
    out.mkdir()
    (out / "rig_report.md").write_text("old")
    with pytest.raises(KeyboardInterrupt), staged_folder(out) as tmp:
        (tmp / "rig_report.png").write_bytes(b"png")
        (tmp / "rig_report.md").write_text("new")
        raise KeyboardInterrupt
    assert sorted(p.name for p in out.iterdir()) == ["rig_report.md"]
    assert (out / "rig_report.md").read_text() == "old"
    with staged_folder(out) as tmp:
        (tmp / "rig_report.md").write_text("new")
        (tmp / "sub").mkdir()
        (tmp / "sub" / "a.csv").write_text("1")
    assert (out / "rig_report.md").read_text() == "new" and (out / "sub" / "a.csv").exists()
    assert not list(out.glob(".partial-*"))


# ---------------------------------------------------------------------------------------------
# physics checks applied by every command that loads a vehicle
# ---------------------------------------------------------------------------------------------


def _inboard_wheels() -> dict:
    """The estate with its wheel centres 5 mm inboard of the beam ends (675 mm)."""
    d = _estate()
    d.pop("right")
    d["left"]["wheel_centre"][1] = 670.0
    d["left"]["pivot"]["centre"][1] = 600.0  # still inboard of the wheel: that rule holds
    d["left"]["spring"]["seat"][1] = 600.0
    return d


def test_kc_and_rig_refuse_wheels_inboard_of_the_beam(tmp_path, no_work, beam_file):
    car = _write(tmp_path, _inboard_wheels())
    needle = ("'beam_length' = 1350 mm", "no longer than the track", "1340 mm")
    refused(_cli("kc", "--beam", beam_file, "--suspension", car, "-o", tmp_path / "kc"),
            *needle)
    refused(_cli("rig", "--beam", beam_file, "--suspension", car, "-o", tmp_path / "rig"),
            *needle)
    refused(_cli("vehicle", "show", car, "--png", tmp_path / "v.png"), *needle)


def test_vehicle_new_refuses_a_beam_longer_than_the_track(tmp_path):
    rows = (VEHICLES / "midsize_estate_hardpoints.csv").read_text().splitlines()
    rows = [("hpl_beam_end,170,800,0" if r.startswith("hpl_beam_end") else r) for r in rows]
    hp = tmp_path / "hp.csv"
    hp.write_text("\n".join(rows) + "\n")
    out = tmp_path / "car.json"
    r = _cli("vehicle", "new", "--hardpoints", hp, "--properties",
             VEHICLES / "midsize_estate_properties.toml", "-o", out)
    refused(r, "'beam_length' = 1600 mm", "no longer than the track")
    assert not out.exists()


# ---------------------------------------------------------------------------------------------
# unbounded work: counts and input sizes within named limits, checked first
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("args,option,limit", [
    (["optimise", "--pop-size", "100000000", "-o", "OUT"], "--pop-size", "pop_size"),
    (["optimise", "--pop-size", "1000", "--generations", "5000", "-o", "OUT"],
     "--pop-size x --generations", "evaluations"),
    (["campaign", "--samples", "1000000000", "--out", "OUT"], "--samples", "samples"),
    (["mesh", "--n-links", "1000000", "-o", "OUT.vtu"], "--n-links", "n_links"),
    (["identify", "--n", "100000", "-o", "OUT.json"], "--n", "n_links"),
])
def test_counts_beyond_the_work_limits_are_refused_first(tmp_path, no_work, args, option,
                                                         limit):
    args = [a.replace("OUT", str(tmp_path / "out")) for a in args]
    lim = LIMITS[limit]
    refused(_cli(*args), option, f"<= {lim.value}", lim.env)
    assert not (tmp_path / "out").exists()


def test_a_work_limit_is_raised_by_its_environment_variable(monkeypatch):
    lim = LIMITS["pop_size"]
    with pytest.raises(LimitError, match=f"--pop-size = 20000: rule '<= {lim.default} "):
        check_limit("pop_size", 20_000, "--pop-size")
    monkeypatch.setenv(lim.env, "50000")
    assert check_limit("pop_size", 20_000, "--pop-size") == 20_000
    monkeypatch.setenv(lim.env, "not a number")  # ignored: the default holds
    assert lim.value == lim.default


def test_oversized_deep_and_endless_inputs_are_refused(tmp_path):
    out = tmp_path / "r.json"
    cap = LIMITS["file_bytes"].value
    big = tmp_path / "big.csv"  # one 60 MB line
    with big.open("w") as f:
        f.write("name,L_upper,L_lower,T,R\n")
        f.write("x" * 60_000_000)
    refused(_cli("evaluate", big, "-o", out), f"larger than {cap} bytes",
            LIMITS["file_bytes"].env)
    wide = tmp_path / "wide.csv"  # a cell beyond the csv module's field limit, under the cap
    wide.write_text("name,L_upper,L_lower,T,R\n" + "a" * 200_000 + ",85,85,5.5,20\n")
    refused(_cli("evaluate", wide, "-o", out), "not valid CSV")
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 200_000 + "]" * 200_000)
    refused(_cli("evaluate", deep, "-o", out), "nested deeper than",
            LIMITS["json_depth"].env)
    car = tmp_path / "deep_car.json"
    car.write_text('{"name": ' + "[" * 200_000 + "]" * 200_000 + "}")
    refused(_cli("vehicle", "show", car, "--png", tmp_path / "v.png"), "nested deeper than")
    zero = tmp_path / "zero.json"
    zero.symlink_to("/dev/zero")
    refused(_cli("evaluate", zero, "-o", out), f"larger than {cap} bytes")
    refused(_cli("vehicle", "show", zero, "--png", tmp_path / "v.png"),
            f"larger than {cap} bytes")
    assert not out.exists()


def test_a_bad_last_row_of_a_big_batch_is_named(tmp_path):
    """60 000 rows, the last one bad and one name repeated: both named (the duplicate check
    is linear: a set, not list.count per row)."""
    rows = ["name,L_upper,L_lower,T,R"]
    rows += [f"d{i},85,85,5.5,20" for i in range(59_998)]
    rows += ["d7,85,85,5.5,20", "last,85,85,five,20"]
    src = tmp_path / "big.csv"
    src.write_text("\n".join(rows) + "\n")
    refused(_cli("evaluate", src, "-o", tmp_path / "r.json"), "'five'", "['d7']",
            "names are unique")


# ---------------------------------------------------------------------------------------------
# cluster addresses: a peer that is not a Dask scheduler is refused in bounded time and memory
# ---------------------------------------------------------------------------------------------


class _Peer:
    """A TCP server on 127.0.0.1 that answers each connection with `reply` (bytes) then holds
    it open, or (reply None) waits for a request like an HTTP server."""

    def __init__(self, reply: bytes | None) -> None:
        self.sock = socket.create_server(("127.0.0.1", 0))
        self.port = self.sock.getsockname()[1]
        self.reply = reply
        self.conns: list[socket.socket] = []
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self) -> None:
        while True:
            try:
                c, _ = self.sock.accept()
            except OSError:
                return
            self.conns.append(c)
            if self.reply is not None:
                c.sendall(self.reply)

    def close(self) -> None:
        for c in self.conns:
            c.close()
        self.sock.close()


@pytest.mark.parametrize("reply,needle", [
    (os.urandom(4096), "not a Dask handshake"),  # random bytes: claims up to 2^64 bytes
    ((1 << 62).to_bytes(8, "little"), "claims 4611686018427387904 bytes"),
    (None, "no Dask handshake within 0.5 s"),  # an HTTP server waits for a request
    ((64).to_bytes(8, "little") + b"\x01" + bytes(7) + (56).to_bytes(8, "little")
     + b"\xc1" * 48, "not a Dask handshake"),  # framed, but the frame is not msgpack
])
def test_a_peer_that_is_not_a_scheduler_is_refused(reply, needle):
    from twistbeam.executor import ClusterError, probe_scheduler

    peer = _Peer(reply)
    try:
        with pytest.raises(ClusterError, match=needle) as e:
            probe_scheduler(f"tcp://127.0.0.1:{peer.port}", timeout=0.5)
        assert e.value.exit_code == 2  # a wrong address: the user's to fix
        assert "\n" not in str(e.value)
    finally:
        peer.close()


def test_a_real_scheduler_passes_the_probe():
    pytest.importorskip("distributed")
    from distributed import LocalCluster

    from twistbeam.executor import probe_scheduler

    with LocalCluster(n_workers=0, processes=False, protocol="tcp://", host="127.0.0.1",
                      dashboard_address=None) as cluster:
        probe_scheduler(cluster.scheduler_address, timeout=5.0)


# ---------------------------------------------------------------------------------------------
# messages that mislead
# ---------------------------------------------------------------------------------------------


def test_messages_name_the_value_as_given(tmp_path, no_work):
    s = tmp_path / "fe.json"
    s.write_text('{"bend_force": Infinity}')
    refused(_cli("fe", "--settings", s, "-o", tmp_path / "fe"), "bend_force = inf", "finite")
    refused(_cli("app", "--host", "", "-o", tmp_path / "app"), "--host = ''")
    refused(_cli("rig", "--stroke", "1e6", "-o", tmp_path / "rig"), "--stroke = 1000000.0 mm",
            "<= 300 mm")
    refused(_cli("rig", "--stroke", "nan", "-o", tmp_path / "rig"), "--stroke = nan mm")


# ---------------------------------------------------------------------------------------------
# interrupts: a SIGKILL loses at most the designs in flight and one journal batch
# ---------------------------------------------------------------------------------------------


@pytest.mark.mbs
def test_sigkill_during_evaluate_keeps_the_journalled_designs(tmp_path):
    import random

    from twistbeam.optimise.problem import JOURNAL_BATCH

    # distinct designs (a repeated one is not computed twice): two journal batches and the
    # two designs the kill waits for, then as many again, so that the kill lands mid-run
    # (the reader kills within one progress line; a design takes ~20 ms)
    n = 4 * JOURNAL_BATCH + 4
    rng = random.Random(2)
    rows = ["name,L_upper,L_lower,T,R"] + [
        f"d{i},{rng.uniform(60, 110):.3f},{rng.uniform(60, 110):.3f},{rng.uniform(4, 7):.3f},"
        f"{rng.uniform(10, 30):.3f}" for i in range(n)]
    src = tmp_path / "b.csv"
    src.write_text("\n".join(rows) + "\n")
    out = tmp_path / "out.json"
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1",
           "TWISTBEAM_PROGRESS_INTERVAL": "0"}
    p = subprocess.Popen([sys.executable, "-m", "twistbeam.cli", "evaluate", str(src), "-o",
                          str(out)], cwd=tmp_path, env=env, stderr=subprocess.PIPE, text=True,
                         stdout=subprocess.DEVNULL)
    done = 0
    assert p.stderr is not None
    # "evaluating designs: k/n ..." per design: wait until two journal batches are finished
    for line in p.stderr:
        if "evaluating designs:" in line:
            done = int(line.split("evaluating designs:")[1].split("/")[0])
            if done >= 2 * JOURNAL_BATCH + 2:
                break
    p.send_signal(signal.SIGKILL)
    p.wait(30)
    assert done >= 2 * JOURNAL_BATCH + 2, "the run ended before the kill"
    journal = tmp_path / ".out.json.evaluations.jsonl"
    lines = journal.read_text().splitlines()
    # baseline + every full batch of the `done` designs: at most one batch lost
    assert len(lines) >= 1 + done - JOURNAL_BATCH, (len(lines), done)
    assert all(json.loads(x)["tag"] for x in lines)  # whole lines only (one write per batch)
    # the rerun takes them from the journal: it prints how many were reused
    r = subprocess.run([sys.executable, "-m", "twistbeam.cli", "evaluate", str(src), "-o",
                        str(out)], cwd=tmp_path, env=env, capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    assert len(json.loads(out.read_text())["results"]) == n


def test_one_error_base_caught_at_the_boundary():
    """Every error twistbeam raises on purpose is a TwistbeamError; an input error exits 2 and
    carries field, value and rule."""
    from twistbeam.errors import TwistbeamError

    e = InputError(field="--pop-size", value=3, rule="<= 2")
    assert isinstance(e, TwistbeamError) and e.exit_code == 2
    assert str(e) == "--pop-size = 3: rule '<= 2'"
    # the parts are read, never parsed from the message (twistbeam.errors)
    whole = InputError("left/right not mirrored")
    assert (whole.field, whole.value, whole.rule) == (None, None, None)

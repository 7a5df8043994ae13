"""Where independent tasks run: a local process pool or a Dask cluster, behind one interface.

`open_executor(cluster, processes)` returns an `Executor`:

- ``cluster=None``: `LocalPool`, today's behaviour: a `ProcessPoolExecutor` of `processes`
  workers ('spawn' by default; `max_tasks_per_child=1` gives every task a fresh interpreter,
  because OpenSees keeps global state per process), or `Inline` (this process) for
  `processes=1, fresh_process=False`.
- ``cluster="tcp://host:8786"``: `DaskExecutor` connected to a running Dask scheduler
  (`dask scheduler` + `dask worker`, docs/cluster.md).
- ``cluster="local:N"``: `DaskExecutor` on a `distributed.LocalCluster` of N single-threaded
  worker processes on 127.0.0.1 (started here, stopped by `close`).

Interface (the same for all): `submit(key, fn, *args)` queues a task (fn must be a module-level
function, picklable by reference); `as_completed()` yields an `Outcome` per task as it
finishes (value, or the exception it raised, or `lost=True` if the process running it died);
`map(fn, items)` returns the values in order (raising the first error); `cancel()` drops
queued work; `close()` shuts down whatever this executor started. Use it as a context manager.

With `fresh_process=True` (the campaign's default) a Dask worker runs each task in a new
interpreter it starts itself, as the local pool does: a sample never sees the solver state
left by the previous one, so the results equal the local run's byte for byte.

Faults on Dask: a worker that dies has its tasks rescheduled on the others by the scheduler
(up to `distributed.scheduler.allowed-failures` deaths per task, then the task's outcome is
`lost`); an exception inside a task is retried `retries` times. Tasks must therefore be
idempotent (the campaign's write their sample atomically, so a repeated task writes the same
files). A lost scheduler cancels every future: `as_completed` then raises `ClusterLostError`
(one line, the address, "rerun to resume"). At connect every worker's versions of twistbeam
(release and a fingerprint of its sources) and of the solvers (openseespy, exudyn) are
compared with this process's; a worker that differs is refused with `VersionMismatchError`
naming both versions, and every task re-checks on the worker (a worker joining later).

BLAS threads: every evaluation, wherever it runs (this process, a local worker, a Dask worker,
a fresh interpreter, a web-app job), runs with the BLAS / OpenMP pools limited to
`BLAS_THREADS` by threadpoolctl (`pinned_blas`). A matrix product summed by two threads adds
in another order than by one, so without the pin the modes differ in the last bits (up to
6e-7 relative after an RBF prediction and a Newton solve); with it they give identical bytes.

Memory allocator: Dask's nanny starts its worker processes with ``MALLOC_TRIM_THRESHOLD_=65536``
(``distributed.nanny.pre-spawn-environ``), which also switches off glibc's dynamic mmap
threshold: every array over 128 KiB is then mapped and unmapped afresh, and an evaluation ran
25-50 % slower there than in a local-pool worker (155 000 page faults per 40 designs against
2 500, issue 26). A Dask worker's first task therefore sets the thresholds glibc's dynamic rule
reaches (`relax_malloc_trim`), and a fresh interpreter started for a task gets the local
pool's environment (without that variable).

Only the standard library, Dask, threadpoolctl, `twistbeam.errors` and the package version
are imported here (the module sits below every stage).
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import importlib.metadata
import logging
import multiprocessing as mp
import os
import pickle
import platform
import re
import socket
import struct
import subprocess
import sys
import tempfile
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from twistbeam import __version__
from twistbeam.codehash import fingerprint
from twistbeam.errors import InputError, SolverError, TwistbeamError
from twistbeam.interrupt import worker_init
from twistbeam.limits import check_limit

#: packages whose versions must agree between this process and every worker
SOLVER_PACKAGES = ("openseespy", "exudyn")
#: seconds to wait for the first worker of a scheduler before giving up
DEFAULT_WORKER_TIMEOUT = 60.0

#: BLAS / OpenMP threads of every evaluation in every execution mode (see the module docstring);
#: one, because the workers are processes (one per core) and one thread per process is what a
#: Dask worker started as in docs/cluster.md has anyway
BLAS_THREADS = 1
#: the environment variables the BLAS / OpenMP libraries read when they load (set for the
#: processes started here, so a library loaded later starts pinned too)
BLAS_ENV = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
            "BLIS_NUM_THREADS", "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")

CLUSTER_HELP = ("where tasks run: omitted = local processes; 'tcp://HOST:PORT' = a running "
                "Dask scheduler; 'local:N' = a local Dask cluster of N workers (docs/cluster.md)")


class ClusterInputError(InputError):
    """A `--cluster` value that is not an address nor 'local:N'; the message gives the rule."""


class ClusterError(TwistbeamError):
    """The cluster cannot be used (no scheduler, no worker); the message says what to do."""


#: seconds the scheduler has to send its handshake after the TCP connection is made (a Dask
#: scheduler sends it at once, unasked)
HANDSHAKE_TIMEOUT = 5.0
#: the largest first message accepted from a scheduler [bytes]; a real handshake is < 1 KiB
HANDSHAKE_MAX_BYTES = 1 << 20


def probe_scheduler(address: str, timeout: float | None = None) -> None:
    """Refuse, in bounded time and memory, a peer at `address` (tcp://host:port) that does not
    answer as a Dask scheduler: it must send, within `timeout` seconds of the connection, one
    length-prefixed message (Dask's TCP framing: an 8-byte little-endian size, then frames)
    of at most `HANDSHAKE_MAX_BYTES` whose first frame is a msgpack map. Dask's own client
    would allocate whatever size the first 8 bytes claim, and an HTTP server, which waits
    for a request, would keep it waiting past its connect timeout."""
    import msgpack  # lazy: the cluster backend's wire format, with a cluster only

    timeout = HANDSHAKE_TIMEOUT if timeout is None else timeout
    hostport = address.split("://", 1)[-1]
    host, _, port = hostport.rpartition(":")
    host = host.strip("[]")
    try:
        port_no = int(port)
    except ValueError:
        raise ClusterError(f"--cluster {address}: no port: rule 'tcp://host:port'") from None
    deadline = time.monotonic() + timeout

    def refuse(why: str) -> ClusterError:
        return NotASchedulerError(f"--cluster {address}: {why}: rule 'the address of a Dask "
                            "scheduler (`dask scheduler` prints it; docs/cluster.md)'")

    def read(sock: socket.socket, n: int) -> bytes:
        buf = bytearray()
        while len(buf) < n:
            left = deadline - time.monotonic()
            if left <= 0:
                raise refuse(f"no Dask handshake within {timeout:g} s (another service on "
                             "that port?)")
            sock.settimeout(left)
            try:
                chunk = sock.recv(min(n - len(buf), 65536))
            except TimeoutError:
                continue
            if not chunk:
                raise refuse("the peer closed the connection before a Dask handshake")
            buf += chunk
        return bytes(buf)

    try:
        sock = socket.create_connection((host, port_no), timeout=timeout)
    except OSError as e:
        raise ClusterError(f"--cluster {address}: cannot connect to a Dask scheduler "
                           f"({type(e).__name__}: {e}); start one with `dask scheduler` "
                           "(docs/cluster.md)") from None
    with sock:
        (size,) = struct.unpack("<Q", read(sock, 8))
        if not 16 <= size <= HANDSHAKE_MAX_BYTES:
            raise refuse(f"the peer's first message claims {size} bytes (not a Dask "
                         f"handshake: 16 to {HANDSHAKE_MAX_BYTES} bytes)")
        body = read(sock, size)
    try:
        (n_frames,) = struct.unpack_from("<Q", body)
        if not 1 <= n_frames <= 64:
            raise InputError(f"n_frames = {n_frames}")
        lengths = struct.unpack_from(f"<{n_frames}Q", body, 8)
        start = 8 * (1 + n_frames)
        if start + sum(lengths) > len(body):
            raise InputError(f"frame lengths = {lengths}")
        header = msgpack.unpackb(body[start:start + lengths[0]], raw=False)
        if not isinstance(header, dict):
            raise InputError(f"header = {header!r}")
    except (struct.error, ValueError, TypeError, msgpack.UnpackException):
        raise refuse("the peer's first message is not a Dask handshake") from None


class NotASchedulerError(ClusterError, InputError):
    """The peer at a --cluster address does not answer as a Dask scheduler (exit 2: the
    address is the user's to fix)."""


class ClusterLostError(ClusterError):
    """The connection to the Dask scheduler was lost during a run."""


class VersionMismatchError(ClusterError, InputError):
    """A worker runs another twistbeam or solver version than this process."""


# ---------------------------------------------------------------------------------------------
# cluster specification
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ClusterSpec:
    """Parsed `--cluster`: kind 'pool' (local processes), 'address' or 'local' (LocalCluster)."""

    kind: str
    address: str | None = None
    n_workers: int | None = None

    def describe(self) -> str:
        if self.kind == "address":
            return f"Dask scheduler {self.address}"
        if self.kind == "local":
            return f"local Dask cluster of {self.n_workers} workers"
        return "local process pool"


_ADDRESS = re.compile(r"^(tcp|tls|inproc|ucx)://[^\s/:]+(:\d{1,5})?/?$")


def parse_cluster(spec: str | None) -> ClusterSpec:
    """`None`/'' -> local pool; 'local:N' -> LocalCluster of N workers; 'tcp://host:port'."""
    if spec is None or spec.strip() == "":
        return ClusterSpec("pool")
    s = spec.strip()
    if s.startswith("local:"):
        n = s.removeprefix("local:")
        # ASCII digits only ('²'.isdigit() is true but int() refuses it), and few enough of
        # them for int() (it refuses more than 4300 digits)
        if not (n.isascii() and n.isdigit() and len(n) <= 18) or int(n) < 1:
            raise ClusterInputError(f"--cluster = {spec!r}: rule 'local:N with N an integer "
                                    ">= 1'")
        # a typo's million workers are refused before any is started
        return ClusterSpec("local", n_workers=check_limit("processes", int(n), "--cluster "
                                                          "local:N"))
    if _ADDRESS.match(s):
        return ClusterSpec("address", address=s.rstrip("/"))
    raise ClusterInputError(f"--cluster = {spec!r}: rule 'a scheduler address such as "
                            "tcp://host:8786, or local:N'")


# ---------------------------------------------------------------------------------------------
# versions
# ---------------------------------------------------------------------------------------------


@functools.cache  # per process: every Dask task re-checks (the loaded modules do not change)
def _dist_version(name: str) -> str:
    try:
        return importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def local_versions() -> dict[str, str]:
    """Versions that must agree across the cluster: twistbeam (release + source fingerprint),
    the solvers (openseespy, exudyn) and Python (major.minor: pickles cross it badly)."""
    # every module and data file: a modified checkout with the same release number would
    # otherwise mix results silently
    out = {"twistbeam": f"{__version__} (sources {fingerprint()})"}
    out.update({p: _dist_version(p) for p in SOLVER_PACKAGES})
    out["python"] = ".".join(platform.python_version_tuple()[:2])
    return out


def version_differences(mine: dict[str, str], theirs: dict[str, str],
                        where: str = "the worker") -> list[str]:
    """'package X on the worker, Y here' for each package whose version differs."""
    return [f"{k} {theirs.get(k, 'missing')!s} on {where}, {mine[k]} here"
            for k in mine if theirs.get(k) != mine[k]]


# ---------------------------------------------------------------------------------------------
# BLAS threads
# ---------------------------------------------------------------------------------------------


def pinned_env(env: dict[str, str] | None = None) -> dict[str, str]:
    """`env` (default: this process's environment) with the BLAS thread variables set to
    `BLAS_THREADS`, for a process started from here."""
    out = dict(os.environ if env is None else env)
    out.update({k: str(BLAS_THREADS) for k in BLAS_ENV})
    return out


@contextlib.contextmanager
def pinned_blas() -> Iterator[None]:
    """Run the block with every loaded BLAS / OpenMP pool limited to `BLAS_THREADS`
    (threadpoolctl), restored afterwards. Entered around every evaluation task, so a library
    loaded since the last task is pinned too."""
    with _blas_controller().limit(limits=BLAS_THREADS):
        yield


#: [(number of imported modules, threadpoolctl's controller of the pools loaded then)]
_CONTROLLER: list[tuple[int, Any]] = []


def _blas_controller() -> Any:
    """threadpoolctl's controller of this process's BLAS / OpenMP pools, found afresh only
    after a module was imported (finding them walks every loaded shared object, ~2.5 ms, per
    evaluation task ~10 % of a `lightweight` evaluation; a native library arrives with the
    import of the extension module that links it). Its `limit` sets and restores the
    pools' thread counts, as `threadpool_limits` does."""
    # lazy: CLI start-up (`twistbeam --help` loads no pipeline module)
    from threadpoolctl import ThreadpoolController

    n = len(sys.modules)
    if not _CONTROLLER or _CONTROLLER[0][0] != n:
        _CONTROLLER[:] = [(n, ThreadpoolController())]
    return _CONTROLLER[0][1]


def pin_blas_for_good() -> None:
    """Limit this process's BLAS / OpenMP pools to `BLAS_THREADS` from now on (a worker
    process: the environment for libraries loaded later, threadpoolctl for those loaded)."""
    # lazy: CLI start-up (`twistbeam --help` loads no pipeline module)
    from threadpoolctl import threadpool_limits

    os.environ.update({k: str(BLAS_THREADS) for k in BLAS_ENV})
    threadpool_limits(limits=BLAS_THREADS)


def pinned_call(fn: Callable[..., Any], *args: Any) -> Any:
    """fn(*args) with the BLAS pools pinned (`pinned_blas`)."""
    with pinned_blas():
        return fn(*args)


def _pinned_worker_init() -> None:
    """Initializer of a local pool's workers: `worker_init` and pinned BLAS threads."""
    worker_init()
    pin_blas_for_good()


#: glibc's mallopt parameters (malloc.h) and the values `relax_malloc_trim` sets: the largest
#: mmap threshold glibc's dynamic rule reaches on 64-bit (DEFAULT_MMAP_THRESHOLD_MAX, 32 MiB)
#: and twice that as the trim threshold (the rule's own ratio)
M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3
MALLOC_MMAP_BYTES = 32 << 20
MALLOC_TRIM_BYTES = 2 * MALLOC_MMAP_BYTES


@functools.cache
def relax_malloc_trim() -> bool:
    """Undo the nanny's ``MALLOC_TRIM_THRESHOLD_=65536`` in this (Dask worker) process: glibc
    then maps and unmaps every allocation over 128 KiB afresh (the variable switches off its
    dynamic thresholds), a page fault per page each time. Sets the mmap and trim thresholds
    to the values the dynamic rule reaches (allocations below 32 MiB from the heap, at most
    64 MiB of free heap kept). Once per process; False where there is no glibc mallopt.
    Allocation addresses do not enter the results: the evaluations stay equal in bytes
    (tests/test_cluster.py compares them with the local pool's)."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        mallopt = ctypes.CDLL("libc.so.6").mallopt
    except (OSError, AttributeError):  # not glibc (musl has no mallopt)
        return False
    mallopt.argtypes, mallopt.restype = [ctypes.c_int, ctypes.c_int], ctypes.c_int
    return bool(mallopt(M_MMAP_THRESHOLD, MALLOC_MMAP_BYTES)
                and mallopt(M_TRIM_THRESHOLD, MALLOC_TRIM_BYTES))


def _checked_call(expected: dict[str, str], fn: Callable[..., Any], *args: Any) -> Any:
    """Run a task on a Dask worker (BLAS pinned, `relax_malloc_trim`) after checking that the
    worker's versions are expected."""
    relax_malloc_trim()
    diff = version_differences(expected, local_versions())
    if diff:
        raise VersionMismatchError("this worker runs other versions than the client: "
                                   + "; ".join(diff))
    return pinned_call(fn, *args)


#: the event-loop callbacks a twistbeam session quiets on the workers of a running scheduler,
#: with the period it gives them [ms] (None: paused): the settings `DaskExecutor(quiet=True)`
#: gives a LocalCluster's workers (its docstring says why), for the operator's `dask worker`
#: processes, which run with Dask's defaults (a profiler sample every 10 ms, ticks every 20 ms)
QUIET_CALLBACKS: dict[str, float | None] = {"profile": None, "profile-cycle": None,
                                            "tick": 1000.0, "monitor": 5000.0}


def _quiet_worker(dask_worker: Any, start: bool = True) -> int:
    """On a Dask worker (`Client.run`): quiet its event loop for one more twistbeam session
    (`start`) or end one (restoring the worker's own settings when no session is left).
    Returns the sessions open on it. The worker's own settings are kept on it the first time,
    so overlapping commands restore them, not each other's."""
    pcs = dask_worker.periodic_callbacks
    own = getattr(dask_worker, "_twistbeam_own_callbacks", None)
    if own is None:
        own = {name: (pcs[name].is_running(), pcs[name].callback_time)
               for name in QUIET_CALLBACKS if name in pcs}
        dask_worker._twistbeam_own_callbacks = own
    n = max(0, getattr(dask_worker, "_twistbeam_sessions", 0) + (1 if start else -1))
    dask_worker._twistbeam_sessions = n
    for name, (running, period) in own.items():
        pc = pcs[name]
        quiet = QUIET_CALLBACKS[name]
        if n and quiet is None:
            pc.stop()
        elif n:
            pc.callback_time = max(period, quiet)
        else:
            pc.callback_time = period
            if running and not pc.is_running():
                pc.start()
    return n


def _fresh_process_call(fn: Callable[..., Any], *args: Any) -> Any:
    """fn(*args) in a new Python interpreter (`python -m twistbeam.executor`), its value
    returned or its exception re-raised here.

    Dask workers are long-lived processes; a campaign sample must not see what the previous
    one left in the solvers' global state, exactly as with the local pool's fresh process per
    task. (multiprocessing cannot be used: Dask's worker processes are daemonic.) A child that
    dies raises `ChildProcessError` with the end of its stderr."""
    with tempfile.TemporaryDirectory(prefix="twistbeam-task-") as tmp:
        task, result = Path(tmp) / "task.pkl", Path(tmp) / "result.pkl"
        task.write_bytes(pickle.dumps((fn, args)))
        # the child imports what this worker imports (a LocalCluster's workers inherit the
        # client's sys.path, not its PYTHONPATH)
        env = {**pinned_env(), "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
        # the variable a Dask nanny sets for its worker (module docstring); not in the
        # local pool's fresh interpreters
        env.pop("MALLOC_TRIM_THRESHOLD_", None)
        proc = subprocess.run([sys.executable, "-m", "twistbeam.executor", str(task),
                               str(result)], env=env, stdout=subprocess.DEVNULL,
                              stderr=subprocess.PIPE, check=False)
        if proc.returncode != 0 or not result.exists():
            tail = proc.stderr.decode(errors="replace").strip().splitlines()[-3:]
            raise ChildProcessError(f"the task's process exited with status {proc.returncode} "
                                    f"(a crash in native code or out of memory): "
                                    + " | ".join(tail))
        ok, value = pickle.loads(result.read_bytes())
    if not ok:
        raise value
    return value


def _fresh_process_main(task: str, result: str) -> None:
    fn, args = pickle.loads(Path(task).read_bytes())
    try:
        out: tuple[bool, Any] = (True, pinned_call(fn, *args))
    except Exception as e:
        out = (False, e)
    Path(result).write_bytes(pickle.dumps(out))


# ---------------------------------------------------------------------------------------------
# the interface
# ---------------------------------------------------------------------------------------------


@dataclass
class Outcome:
    """The end of one task: its value, or the exception it raised, or `lost` (its process
    died: a crash in native code, out of memory, a killed worker)."""

    key: str
    value: Any = None
    error: BaseException | None = None
    lost: bool = False

    @property
    def ok(self) -> bool:
        return self.error is None and not self.lost


class Executor:
    """Base of the executors; see the module docstring for the contract."""

    description = "executor"
    n_workers = 1

    def submit(self, key: str, fn: Callable[..., Any], *args: Any) -> None:
        raise NotImplementedError

    def as_completed(self) -> Iterator[Outcome]:
        raise NotImplementedError

    def cancel(self) -> None:
        """Drop the tasks not yet started (running ones finish or die with the workers)."""

    def close(self) -> None:
        """Release the workers this executor started."""

    def results(self, describe: Callable[[str], str],
                lost_error: type[TwistbeamError] = SolverError) -> Iterator[tuple[str, Any]]:
        """(key, value) of each submitted task as it finishes. The first task that raised
        re-raises its exception, a task whose process died raises `lost_error` with
        `describe(key)`; either way the tasks not yet started are cancelled."""
        for o in self.as_completed():
            if o.error is not None:
                self.cancel()
                raise o.error
            if o.lost:
                self.cancel()
                raise lost_error(f"{describe(o.key)}: the process running it died (a crash "
                                 "in native code or out of memory)")
            yield o.key, o.value

    def map(self, fn: Callable[..., Any], items: Sequence[Any]) -> list[Any]:
        """fn(item) for every item, in order; the first failed task raises."""
        for i, it in enumerate(items):
            self.submit(str(i), fn, it)
        out = {int(k): v for k, v in self.results(lambda k: f"task {k} of {fn.__qualname__}",
                                                  ClusterError)}
        return [out[i] for i in range(len(items))]

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, exc_type: object, *exc: object) -> None:
        if exc_type is not None:
            self.cancel()
        self.close()


class Inline(Executor):
    """Every task in this process, one by one as `as_completed` asks (debugging, cheap tasks)."""

    description = "this process"

    def __init__(self) -> None:
        self._queue: list[tuple[str, Callable[..., Any], tuple[Any, ...]]] = []

    def submit(self, key: str, fn: Callable[..., Any], *args: Any) -> None:
        self._queue.append((key, fn, args))

    def as_completed(self) -> Iterator[Outcome]:
        while self._queue:
            key, fn, args = self._queue.pop(0)
            try:
                value = pinned_call(fn, *args)
            except Exception as e:
                yield Outcome(key, error=e)
            else:
                yield Outcome(key, value)

    def cancel(self) -> None:
        self._queue.clear()


class LocalPool(Executor):
    """A process pool on this machine (`concurrent.futures.ProcessPoolExecutor`).

    A worker that dies breaks the whole pool (Python's rule): every task still in the pool is
    then reported `lost`, and the pool is rebuilt for later submissions; the caller decides
    which lost task to rerun (the campaign reruns each alone)."""

    def __init__(self, processes: int = 2, *, fresh_process: bool = True,
                 start_method: str = "spawn") -> None:
        if isinstance(processes, bool) or not isinstance(processes, int) or processes < 1:
            raise InputError(f"processes = {processes!r}: rule 'an integer >= 1'")
        self.n_workers = processes
        self.fresh_process = fresh_process
        methods = mp.get_all_start_methods()
        self.start_method = start_method if start_method in methods else "spawn"
        self.description = (f"local pool of {processes} processes"
                            + (" (fresh per task)" if fresh_process else ""))
        self._pool: ProcessPoolExecutor | None = None
        self._futures: dict[Future[Any], str] = {}

    def _get_pool(self) -> ProcessPoolExecutor:
        if self._pool is None:
            # workers ignore Ctrl-C (this process stops them) and die with it
            self._pool = ProcessPoolExecutor(
                max_workers=self.n_workers, mp_context=mp.get_context(self.start_method),
                max_tasks_per_child=1 if self.fresh_process else None,
                initializer=_pinned_worker_init)
        return self._pool

    def submit(self, key: str, fn: Callable[..., Any], *args: Any) -> None:
        # pinned per task too: a fork-started worker inherits this process's pools
        self._futures[self._get_pool().submit(pinned_call, fn, *args)] = key

    def as_completed(self) -> Iterator[Outcome]:
        broken = False
        while self._futures:
            done, _ = wait(list(self._futures), return_when=FIRST_COMPLETED)
            for f in done:
                key = self._futures.pop(f)
                try:
                    yield Outcome(key, f.result())
                except BrokenProcessPool:
                    broken = True
                    yield Outcome(key, lost=True)
                except Exception as e:
                    yield Outcome(key, error=e)
            if broken and self._pool is not None:
                self._pool.shutdown(wait=False, cancel_futures=True)
                self._pool = None

    def cancel(self) -> None:
        """Drop the queued tasks and kill the running ones' workers (an interrupt or a failed
        map must not wait for them; shutdown() alone would leave them running, and the
        interpreter's exit would then wait for them)."""
        self._futures.clear()
        if self._pool is None:
            return
        procs = list((getattr(self._pool, "_processes", None) or {}).values())
        if not procs:
            self._pool.shutdown(wait=False, cancel_futures=True)
        else:
            # kill the workers (taken before shutdown(), which forgets them); the pool then
            # fails its pending futures as broken and its manager thread ends. Futures are
            # not cancelled one by one: the manager would then fail on them (InvalidStateError)
            for p in procs:
                p.terminate()
            for p in procs:
                p.join(timeout=5)
            self._pool.shutdown(wait=True)
        self._pool = None

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True)
            self._pool = None


class DaskExecutor(Executor):
    """Tasks on a Dask cluster: a running scheduler (`address`) or a LocalCluster (`n_workers`).

    retries: how often a task that raised is rerun (a dead worker's tasks are rescheduled by
    the scheduler in any case). fresh_process: run every task in a new interpreter started by
    the worker (`_fresh_process_call`; campaign samples, as the local pool does).
    worker_timeout: seconds to wait for the first worker.

    For a LocalCluster (`n_workers`), start_method is how its nannies start the worker
    processes ('spawn', Dask's default, or 'fork', as `EvaluationPool`'s local pool does:
    the workers then inherit this process's imports instead of importing Dask, twistbeam,
    scipy and Exudyn afresh; issue 26 measured it in benchmarks/bench_cluster_batch.py), and
    quiet whether its event loops keep to what a command needs: no statistical profiler (a
    stack sample of the task's thread every 10 ms, for a dashboard that is not served), a
    blocked-loop check once a second instead of every 20 ms and a resource sample every 5 s
    instead of 0.5 s (each wake-up takes the GIL from the task's thread); False: Dask's
    defaults.
    A running scheduler's workers are started by their operator, with Dask's defaults unless
    the operator says otherwise; with quiet, this session pauses their profiler and slows
    their ticks the same way while it is connected (`_quiet_worker`, restored at close)."""

    def __init__(self, address: str | None = None, n_workers: int | None = None, *,
                 retries: int = 2, check_versions: bool = True, fresh_process: bool = False,
                 worker_timeout: float = DEFAULT_WORKER_TIMEOUT,
                 log_file: Path | None = None, start_method: str = "spawn",
                 quiet: bool = False) -> None:
        try:
            # lazy: the cluster backend, with a cluster only
            from distributed import Client, LocalCluster
        except ImportError as e:  # pragma: no cover - distributed is a dependency
            raise ClusterError(f"--cluster needs Dask distributed ({e}); pip install "
                               "distributed") from None
        self.retries = retries
        self.fresh_process = fresh_process
        self._cluster: Any = None
        self._futures: dict[Any, str] = {}
        self._cancelled = False
        # Dask's own log lines (a dead worker's "Couldn't gather ... rescheduling", the
        # reconnect attempts) go to a file; the user's terminal gets the one-line outcome
        self.log_file = Path(log_file) if log_file is not None else default_dask_log()
        self._restore_logs: Callable[[], None] | None = route_dask_logs(self.log_file)
        if address is None:
            n = int(n_workers or 1)
            # one thread per worker: the FE and multibody solvers keep per-process state
            if start_method not in mp.get_all_start_methods():
                start_method = "spawn"
            import dask  # lazy: the cluster backend, with a cluster only

            quiet_loops = {"distributed.worker.profile.enabled": False,
                           "distributed.admin.tick.interval": "1000ms",
                           "distributed.admin.system-monitor.interval": "5000ms"}
            # read by each nanny as it starts its worker (and passed on to the worker)
            with warnings.catch_warnings(), dask.config.set(
                    {"distributed.worker.multiprocessing-method": start_method,
                     **(quiet_loops if quiet else {})}):
                # its HTTP server (health checks) moves off a busy port 8787 with a warning
                # that only means another Dask cluster runs on this machine
                warnings.filterwarnings("ignore", message="Port .* is already in use")
                self._cluster = LocalCluster(n_workers=n, threads_per_worker=1,
                                             processes=True, host="127.0.0.1",
                                             dashboard_address=None)
            address = self._cluster.scheduler_address
            self.description = f"local Dask cluster of {n} workers ({address})"
        else:
            self.description = f"Dask scheduler {address}"
        self.address = address
        if self._cluster is None:
            probe_scheduler(address)  # a peer that is not a scheduler: refused, bounded
        try:
            self.client = Client(address, timeout=10, set_as_default=False)
        except (OSError, TimeoutError) as e:
            self.close()
            raise ClusterError(f"--cluster {address}: cannot connect to a Dask scheduler "
                               f"({type(e).__name__}: {e}); start one with `dask scheduler` "
                               "(docs/cluster.md)") from None
        try:
            self.client.wait_for_workers(1, timeout=worker_timeout)
        except TimeoutError:
            self.close()
            raise ClusterError(f"--cluster {address}: no worker connected within "
                               f"{worker_timeout:g} s; start workers with `dask worker "
                               f"{address}` (docs/cluster.md)") from None
        self.expected = local_versions()
        if check_versions:
            try:
                self.check_versions()
            except BaseException:
                self.close()
                raise
        workers = self.client.scheduler_info(n_workers=-1)["workers"]
        threaded = sorted(a for a, w in workers.items() if w.get("nthreads", 1) != 1)
        if threaded:
            nt = workers[threaded[0]]["nthreads"]
            self.close()
            raise ClusterError(f"--cluster {address}: worker {threaded[0]} has {nt} threads: "
                               "rule 'one thread per worker process' (OpenSees and Exudyn keep "
                               "one model per process; start workers with `dask worker --nthreads "
                               "1 --nworkers N`, docs/cluster.md)")
        self.n_workers = max(1, len(workers))
        self._quieted = False
        if self._cluster is None and quiet:
            # the operator's workers: quiet for this session (a LocalCluster's are from
            # the start); a worker that refuses (an older Dask) keeps its settings
            with contextlib.suppress(Exception):
                self.client.run(_quiet_worker, start=True)
                self._quieted = True

    def check_versions(self) -> None:
        """Refuse the cluster if the scheduler's or any worker's versions differ from this
        process's (the scheduler unpickles the task graphs, so it needs twistbeam too)."""
        try:
            theirs = {"scheduler": self.client.run_on_scheduler(local_versions)}
            theirs.update(sorted(self.client.run(local_versions).items()))
        except Exception as e:  # e.g. a worker without twistbeam cannot unpickle the call
            raise VersionMismatchError(
                f"--cluster {self.address}: the scheduler or a worker cannot run twistbeam "
                f"({type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}); install "
                "the same twistbeam, openseespy and exudyn on the scheduler and every worker "
                "(docs/cluster.md)") from None
        for worker, v in theirs.items():
            diff = version_differences(self.expected, v, "the scheduler" if worker ==
                                       "scheduler" else "the worker")
            if diff:
                raise VersionMismatchError(
                    f"--cluster {self.address}: {'' if worker == 'scheduler' else 'worker '}"
                    f"{worker} refused: " + "; ".join(diff)
                    + ": rule 'the scheduler and every worker run the same twistbeam, "
                    "openseespy and exudyn as this machine' (docs/cluster.md)")

    def submit(self, key: str, fn: Callable[..., Any], *args: Any) -> None:
        call = (_fresh_process_call, fn, *args) if self.fresh_process else (fn, *args)
        fut = self.client.submit(_checked_call, self.expected, *call, pure=False,
                                 retries=self.retries, key=f"{key}-{time.time_ns()}")
        self._futures[fut] = key

    def as_completed(self) -> Iterator[Outcome]:
        # lazy: the cluster backend, with a cluster only
        from distributed import as_completed
        from distributed.scheduler import KilledWorker

        pending = dict(self._futures)
        for fut in as_completed(list(pending), loop=self.client.loop):
            key = pending.pop(fut)
            self._futures.pop(fut, None)
            if fut.status == "cancelled":
                if self._cancelled:
                    continue
                self._lost()
            try:
                out = Outcome(key, fut.result())
            except KilledWorker:
                out = Outcome(key, lost=True)
            except VersionMismatchError:
                raise
            except Exception as e:
                # an exception the task raised (status 'error') is the task's outcome; any
                # other (CommClosedError while fetching a finished result, ...) means the
                # connection is gone, even if the client has not noticed yet
                if fut.status != "error" or self.client.status not in ("running",
                                                                       "newly-created"):
                    self._lost()
                out = Outcome(key, error=e)
            yield out

    def _lost(self) -> None:
        addr = self.address
        self._cancelled = True
        self.close(quiet=True)
        raise ClusterLostError(f"lost the Dask scheduler {addr} (stopped or unreachable); "
                               "the finished results are saved: rerun the command, with "
                               "this or another --cluster or without, to resume (Dask's log: "
                               f"{self.log_file})")

    def cancel(self) -> None:
        self._cancelled = True
        if self._futures and self.client is not None and self.client.status == "running":
            self.client.cancel(list(self._futures))
        self._futures.clear()

    def close(self, quiet: bool = False) -> None:
        client, self.client = getattr(self, "client", None), None  # type: ignore[assignment]  # client is set in __init__; None once closed
        if client is not None and getattr(self, "_quieted", False) and not quiet:
            with contextlib.suppress(Exception):  # the workers' own settings back
                client.run(_quiet_worker, start=False)
        if client is not None:
            # after a lost scheduler the client's reconnect loop logs tracebacks when it is
            # cancelled by close(); the user gets the one-line ClusterLostError instead
            if quiet:
                logging.disable(logging.CRITICAL)
            try:
                client.close(timeout=5)
            except Exception:
                pass  # closing a client whose scheduler is gone may time out: nothing to keep
            finally:
                if quiet:
                    logging.disable(logging.NOTSET)
        self._close_cluster()
        restore, self._restore_logs = getattr(self, "_restore_logs", None), None
        if restore is not None:
            restore()

    def _close_cluster(self) -> None:
        if self._cluster is not None:
            # the nanny warns when a worker takes > 4 s to exit and kills it: expected here
            # (nothing is running any more), so not shown to the user
            nanny = logging.getLogger("distributed.nanny")
            level = nanny.level
            nanny.setLevel(logging.ERROR)
            try:
                self._cluster.close()
            finally:
                nanny.setLevel(level)
            self._cluster = None


def default_dask_log() -> Path:
    """Where Dask's log lines go when the caller names no file: the temporary folder."""
    return Path(tempfile.gettempdir()) / f"twistbeam-dask-{os.getuid()}.log"


def route_dask_logs(path: Path) -> Callable[[], None]:
    """Send the ``distributed`` loggers of this process to the file `path` (appended) instead
    of the terminal; returns the function that restores the previous handlers."""
    path.parent.mkdir(parents=True, exist_ok=True)
    handler = logging.FileHandler(path, encoding="utf-8")
    handler.setFormatter(logging.Formatter("%(asctime)s %(name)s %(levelname)s %(message)s"))
    lg = logging.getLogger("distributed")
    old, propagate = list(lg.handlers), lg.propagate
    for h in old:
        lg.removeHandler(h)
    lg.addHandler(handler)
    lg.propagate = False

    def restore() -> None:
        lg.removeHandler(handler)
        handler.close()
        for h in old:
            lg.addHandler(h)
        lg.propagate = propagate

    return restore


def open_executor(cluster: str | ClusterSpec | None = None, processes: int = 2, *,
                  fresh_process: bool = True, start_method: str = "spawn",
                  retries: int = 2, log_file: Path | None = None,
                  dask_quiet: bool = True) -> Executor:
    """The executor for `--cluster` (None: local processes, as without Dask).

    fresh_process: a new interpreter per task (local pool and Dask). log_file: where Dask's
    log lines go (default `default_dask_log`). processes applies to the local pool;
    start_method to the local pool and to the worker processes of a 'local:N' cluster (both
    started alike); dask_quiet: a 'local:N' cluster without Dask's profiler and with slower
    event-loop ticks (`DaskExecutor`).
    processes=1 with fresh_process=False runs inline here."""
    spec = cluster if isinstance(cluster, ClusterSpec) else parse_cluster(cluster)
    if spec.kind == "address":
        return DaskExecutor(spec.address, retries=retries, fresh_process=fresh_process,
                            log_file=log_file, quiet=dask_quiet)
    if spec.kind == "local":
        return DaskExecutor(None, spec.n_workers, retries=retries, fresh_process=fresh_process,
                            log_file=log_file, start_method=start_method, quiet=dask_quiet)
    if processes == 1 and not fresh_process:
        return Inline()
    return LocalPool(processes, fresh_process=fresh_process, start_method=start_method)


if __name__ == "__main__":  # the child of `_fresh_process_call`
    _fresh_process_main(sys.argv[1], sys.argv[2])

"""File I/O shared by every stage: the one input reader, the one output-path check, atomic
writes, content hashes and the one formatter of validation errors.

- Reading (`read_text_file`, `load_structured`): UTF-8, with or without a byte-order mark
  (Excel's "CSV UTF-8"); an undecodable or binary file is refused in one line; a suffix the
  reader does not know is "unsupported format", never a parse error of the wrong format.
- Writing: `check_output_path` runs before any computation (a writable folder, not a
  directory where a file is wanted, not under an existing file, not one of the inputs, a
  suffix that names the format written). Every file is written to a temporary sibling and
  renamed into place (atomic on POSIX), with the permissions the umask gives a new file.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import io
import json
import os
import shutil
import stat
import tempfile
import tomllib
from collections.abc import Iterable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, TypeVar

import numpy as np
from pydantic import ValidationError

from twistbeam.errors import InputError, LimitError
from twistbeam.limits import LIMITS

if TYPE_CHECKING:
    from pydantic import BaseModel

M = TypeVar("M", bound="BaseModel")


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write bytes to `path` atomically (temporary file in the same folder, then rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:  # an existing file keeps its mode; a new one gets what the umask gives
        mode = stat.S_IMODE(path.stat().st_mode)
    except OSError:
        mode = 0o666 & ~_umask()
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fchmod(f.fileno(), mode)  # mkstemp creates 0600
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


FIGURE_SUFFIXES = (".png", ".svg", ".pdf")  # the formats save_figure writes, named by suffix


def save_figure(fig: Any, path: str | Path, dpi: int = 130) -> Path:
    """Save a matplotlib figure atomically in the format its suffix names (PNG, SVG or PDF;
    PNG for any other suffix) and close it (if pyplot-managed). The one figure writer of
    every stage (FE plots, reports), so all honour the same suffix rule and atomic write."""
    path = Path(path)
    suffix = path.suffix.lower()
    fmt = suffix[1:] if suffix in FIGURE_SUFFIXES else "png"
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=dpi, bbox_inches="tight")
    if fig.canvas.manager is not None:  # created by pyplot: release it
        import matplotlib.pyplot as plt  # lazy: matplotlib, when a figure is drawn only

        plt.close(fig)
    atomic_write_bytes(path, buf.getvalue())
    return path


def _umask() -> int:
    """The process umask, read without changing it where the system allows."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    old = os.umask(0o022)
    os.umask(old)
    return old


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write text (UTF-8) to `path` atomically."""
    atomic_write_bytes(path, text.encode("utf-8"))


def csv_text(cols: Mapping[str, Sequence[Any] | np.ndarray]) -> str:
    """Columns (name -> equal-length values) as CSV text: a header row, then one row per index;
    strings as they are, numbers with 10 significant digits (units belong in the names)."""
    keys = list(cols)
    n = len(cols[keys[0]]) if keys else 0
    lines = [",".join(keys)]
    for i in range(n):
        lines.append(",".join(v if isinstance(v := cols[c][i], str) else f"{float(v):.10g}"
                              for c in keys))
    return "\n".join(lines) + "\n"


def atomic_write_json(path: str | Path, obj: Any) -> None:
    """Write a JSON document atomically (indented, trailing newline)."""
    atomic_write_text(path, json.dumps(obj, indent=2, default=_json_default) + "\n")


def atomic_write_npz(path: str | Path, **arrays: np.ndarray) -> None:
    """Write a compressed NPZ archive atomically."""
    buf = io.BytesIO()
    named: dict[str, Any] = dict(arrays)  # numpy's stub types **kwds too narrowly
    np.savez_compressed(buf, **named)
    atomic_write_bytes(path, buf.getvalue())


def _json_default(o: Any) -> Any:
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.floating | np.integer):
        return o.item()
    if isinstance(o, Path):
        return str(o)
    if hasattr(o, "model_dump"):  # a pydantic model nested in a plain dict
        return o.model_dump(mode="json")
    if dataclasses.is_dataclass(o) and not isinstance(o, type):
        return dataclasses.asdict(o)
    raise TypeError(f"cannot serialise {type(o).__name__} to JSON")


def content_hash(obj: Any, length: int = 16) -> str:
    """Stable hex digest of a JSON-serialisable object (keys sorted)."""
    text = json.dumps(obj, sort_keys=True, default=_json_default, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:length]


def loc_text(loc: Sequence[Any]) -> str:
    """A pydantic error location as a dotted field name (`left.spring.rate`); a key from the
    file that is not plain printable text (a line break, a control character) shown quoted,
    so a message stays one line per problem."""
    return ".".join(str(p) if not isinstance(p, str) or (p.isprintable() and p.strip() == p
                                                         and p) else repr(p) for p in loc)


def validation_problems(err: Any, names: Mapping[str, str] | None = None) -> list[str]:
    """One line per problem of a pydantic ValidationError: field, given value, rule.

    `field = value: rule`, or `field: missing: rule 'field required'`; containers are not
    echoed (they can be long); pydantic's documentation links are never shown. `names` maps a
    top-level field to what the user typed (a settings model built from options: `n` ->
    `--n`), so the message names the option.
    """
    out = []
    for e in err.errors(include_url=False):
        where = list(e["loc"])
        if names and where and where[0] in names:
            where[0] = names[where[0]]
        loc = loc_text(where)
        msg = error_rule(e)
        if e["type"] == "missing":
            out.append(f"{loc or '(file)'}: missing: rule 'field required'")
            continue
        inp = e.get("input")
        shown = "" if isinstance(inp, dict | list) else f" = {inp!r}"
        out.append(f"{loc}{shown}: {msg}" if loc else msg)
    return out


def error_rule(e: Any) -> str:
    """The rule of one pydantic error entry, as `rule '...'`: a validator's own message (which
    states its rule) as it is; pydantic's built-in ones ('Input should be greater than 0')
    restated as the rule ('rule 'greater than 0''), an unknown field as such."""
    msg = str(e["msg"]).removeprefix("Value error, ").removeprefix("Assertion failed, ")
    if "rule '" in msg:
        return msg
    if e.get("type") == "extra_forbidden":
        return "rule 'a known field (Extra inputs are not permitted: a misspelt key?)'"
    return f"rule '{msg.removeprefix('Input should be ')}'"


def format_validation_error(title: str, err: Any, names: Mapping[str, str] | None = None
                            ) -> str:
    """The title, then one indented line per problem (`validation_problems`)."""
    return "\n  ".join([title, *validation_problems(err, names)])


def validated(model: type[M], raw: Any, title: str) -> M:
    """`model.model_validate(raw)`, a pydantic ValidationError turned into the `InputError`
    `title`, then one line per problem (field, value, rule)."""
    try:
        return model.model_validate(raw)
    except ValidationError as e:
        raise InputError(format_validation_error(f"{title}: invalid", e)) from None


# ---------------------------------------------------------------------------------------------
# the one reader
# ---------------------------------------------------------------------------------------------


def read_text_file(path: str | Path, what: str = "file") -> str:
    """Text of a UTF-8 file (a byte-order mark is dropped); `InputError` in one line if the
    file cannot be read or is not UTF-8 text. `what` names the file in messages."""
    path = Path(path)
    cap = LIMITS["file_bytes"]
    try:
        with path.open("rb") as f:  # a bounded read: /dev/zero or a huge file is refused
            data = f.read(cap.value + 1)
    except IsADirectoryError:
        raise InputError(f"{what} {path}: is a directory: rule 'a file'") from None
    except FileNotFoundError:
        raise InputError(f"{what} {path}: not found: rule 'an existing file'") from None
    except OSError as e:
        raise InputError(f"{what} {path}: cannot read ({e.strerror}): rule 'a readable file'"
                         ) from None
    if len(data) > cap.value:
        raise LimitError(f"{what} {path}: larger than {cap.value} bytes: rule 'at most "
                         f"{cap.value} bytes ({cap.what}; a work limit: set {cap.env} to raise "
                         "it)'")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise InputError(f"{what} {path}: byte 0x{data[e.start]:02x} at offset {e.start} is not "
                         "UTF-8: rule 'a UTF-8 text file'") from None
    if "\x00" in text:
        raise InputError(f"{what} {path}: contains NUL bytes (a binary file?): rule 'a UTF-8 "
                         "text file'")
    return text


def load_structured(path: str | Path, what: str = "file",
                    suffixes: Sequence[str] = (".json", ".toml")) -> Any:
    """Parsed JSON or TOML document of `path`, chosen by suffix; one-line `InputError`s."""
    path = Path(path)
    suffix = path.suffix.lower()
    if path.is_dir():  # the more telling rule ('' as a path is the folder '.')
        raise InputError(f"{what} {path}: is a directory: rule 'a file'")
    if suffix not in suffixes:
        raise InputError(f"{what} {path}: unsupported format {suffix or '(no suffix)'!r}: rule "
                         f"'one of {', '.join(suffixes)}'")
    text = read_text_file(path, what)
    return parse_structured(text, suffix, f"{what} {path}")


def parse_structured(text: str, suffix: str, where: str) -> Any:
    """JSON (`suffix` '.json') or TOML text parsed, its nesting within the `json_depth` limit;
    one-line `InputError`s naming `where`."""
    cap = LIMITS["json_depth"]
    too_deep = LimitError(f"{where}: nested deeper than {cap.value} levels: rule 'at most "
                          f"{cap.value} levels ({cap.what}; a work limit: set {cap.env} to "
                          "raise it)'")
    try:
        doc = tomllib.loads(text) if suffix == ".toml" else json.loads(text)
    except (tomllib.TOMLDecodeError, json.JSONDecodeError) as e:
        fmt = suffix[1:].upper()
        raise InputError(f"{where}: not valid {fmt}: {e}: rule 'a {fmt} document'") from None
    except RecursionError:  # the parsers recurse per level: far beyond the limit
        raise too_deep from None
    if nesting_depth(doc) > cap.value:
        raise too_deep
    return doc


def nesting_depth(doc: Any) -> int:
    """Nesting depth of a parsed JSON/TOML document (a scalar is 0), without recursion."""
    # level by level, carrying only the containers (the scalars, most of a document, are
    # looked at once and dropped: the shipped surrogate's 4 MB in 0.08 s instead of 0.2)
    level = [doc] if isinstance(doc, dict | list) else []
    depth = 0
    while level:
        depth += 1
        inner: list = []
        for node in level:
            inner += [v for v in (node.values() if isinstance(node, dict) else node)
                      if isinstance(v, dict | list)]
        level = inner
    return depth


# ---------------------------------------------------------------------------------------------
# the one output-path check
# ---------------------------------------------------------------------------------------------


def check_output_path(path: str | Path, *, option: str = "-o",
                      kind: Literal["file", "dir"] = "file",
                      suffixes: Sequence[str] | None = None,
                      inputs: Iterable[str | Path | None] = ()) -> Path:
    """Check an output path before any computation; returns it. `InputError` if it is not
    usable: a file wanted where a directory is (or the reverse), a path under an existing
    file, a folder where nothing can be created, one of `inputs`, or (for files) a suffix
    outside `suffixes` (the suffix names the format written). Creates nothing: it probes the
    nearest existing folder with a temporary file (the writers create missing folders).
    """
    path = Path(path)
    where = f"{option} {path}"
    for p in inputs:
        if p is not None and _same_file(path, Path(p)):
            raise InputError(f"{where}: is the input file {p}: rule 'the output must not "
                             "overwrite an input'")
    if kind == "file" and path.is_dir():
        raise InputError(f"{where}: is a directory: rule 'a file path'")
    if kind == "dir" and path.exists() and not path.is_dir():
        raise InputError(f"{where}: is a file: rule 'a directory path'")
    for parent in path.parents:
        if parent.exists() and not parent.is_dir():
            raise InputError(f"{where}: {parent} is a file: rule 'a path under directories'")
    if kind == "file" and suffixes is not None and path.suffix.lower() not in suffixes:
        raise InputError(f"{where}: unsupported format {path.suffix or '(no suffix)'!r}: rule "
                         f"'the suffix names the format: {', '.join(suffixes)}'")
    folder = path if kind == "dir" else path.parent
    while not folder.exists() and folder != folder.parent:  # nothing is created here
        folder = folder.parent
    try:
        fd, probe = tempfile.mkstemp(prefix=".twistbeam-probe.", dir=folder)
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise InputError(f"{where}: cannot write in {folder} ({e.strerror}): rule 'a "
                         "writable location'") from None
    if path.exists() and kind == "file" and not os.access(path, os.W_OK):
        raise InputError(f"{where}: not writable: rule 'a writable file'")
    return path


@contextlib.contextmanager
def staged_folder(out: str | Path) -> Iterator[Path]:
    """A temporary folder inside `out` (`.partial-*`, hidden) to write a report into; on
    success its files are renamed into `out` (each rename atomic), on any failure or
    interrupt it is removed, so `out` holds the previous report or the whole new one, never
    a part. A SIGKILL leaves the `.partial-*` folder, named as what it is."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=".partial-", dir=out))
    try:
        yield tmp
        for p in sorted(tmp.rglob("*")):
            if p.is_file():
                dest = out / p.relative_to(tmp)
                dest.parent.mkdir(parents=True, exist_ok=True)
                os.replace(p, dest)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _same_file(a: Path, b: Path) -> bool:
    try:
        if a.exists() and b.exists():
            return a.samefile(b)
        return a.resolve() == b.resolve()
    except OSError:
        return False

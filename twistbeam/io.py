"""Atomic file writes and content hashes shared by every stage that saves results.

Nothing already computed may be lost when a run is interrupted: every file is written to a
temporary sibling and renamed into place (rename is atomic on POSIX file systems).
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write bytes to `path` atomically (temporary file in the same folder, then rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write text (UTF-8) to `path` atomically."""
    atomic_write_bytes(path, text.encode("utf-8"))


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
    raise TypeError(f"cannot serialise {type(o).__name__} to JSON")


def content_hash(obj: Any, length: int = 16) -> str:
    """Stable hex digest of a JSON-serialisable object (keys sorted)."""
    text = json.dumps(obj, sort_keys=True, default=_json_default, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:length]


def format_validation_error(title: str, err: Exception) -> str:
    """One line per problem of a pydantic ValidationError: field path, message, given value."""
    lines = [title]
    for e in err.errors():  # type: ignore[attr-defined]
        loc = ".".join(str(p) for p in e["loc"]) or "(file)"
        msg = e["msg"].removeprefix("Value error, ")
        inp = e.get("input")
        shown = "" if isinstance(inp, dict | list) else f" (got {inp!r})"
        lines.append(f"  {loc}: {msg}{shown}")
    return "\n".join(lines)

"""JSON files that a reader never sees half-written (summary.json, study records)."""

from __future__ import annotations

import json
import math
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

import numpy as np


def to_jsonable(value: Any) -> Any:
    """numpy scalars/arrays to plain Python; non-finite floats to None (valid JSON)."""
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return [to_jsonable(v) for v in value.tolist()]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


@contextmanager
def replaced_atomically(path: str | Path, mode: str = "w") -> Iterator[IO[Any]]:
    """A file opened with ``mode`` ("w" or "wb") whose content appears at ``path`` only once
    complete: it is written to a temporary file in the same folder, flushed to disk and
    renamed over ``path``; on an error nothing is left. The file gets the permissions a plain
    ``open`` would give it (those of the umask, where mkstemp's are owner-only)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, mode) as fh:  # owns fd from here: closed on any error
            umask = os.umask(0)
            os.umask(umask)
            os.fchmod(fh.fileno(), 0o666 & ~umask)
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_json_atomic(path: str | Path, data: Any) -> Path:
    """Write JSON (:func:`to_jsonable` of ``data``) by :func:`replaced_atomically`."""
    with replaced_atomically(path) as fh:
        json.dump(to_jsonable(data), fh, indent=1, sort_keys=True, allow_nan=False)
    return Path(path)

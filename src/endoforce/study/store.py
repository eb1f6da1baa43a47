"""Results store of a study: one JSON file per finished or failed point, written atomically.

Layout under the output folder::

    points/<key>.json      one record per point: status "ok" (outputs) or "error" (message,
                           traceback); written to a temporary file, then os.replace'd, so a
                           reader never sees half a record and a killed run loses no point.
    study.json             the validated study description
    results.csv, results.nc, bands.nc, plots/   assembled from the point files
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

POINTS_DIR = "points"


def point_path(out_dir: str | Path, key: str) -> Path:
    return Path(out_dir) / POINTS_DIR / f"{key}.json"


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


def write_json_atomic(path: str | Path, data: Any) -> Path:
    """Write JSON to a temporary file in the same folder, fsync, then os.replace into place."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as fh:
            json.dump(to_jsonable(data), fh, indent=1, sort_keys=True, allow_nan=False)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def read_record(out_dir: str | Path, key: str) -> dict[str, Any] | None:
    """The stored record of a point, or None if absent or unreadable (then it is recomputed)."""
    path = point_path(out_dir, key)
    try:
        with open(path) as fh:
            record = json.load(fh)
    except (OSError, json.JSONDecodeError):
        return None
    if not isinstance(record, dict) or record.get("key") != key:
        return None
    return record


def is_finished(record: dict[str, Any] | None) -> bool:
    return record is not None and record.get("status") == "ok"

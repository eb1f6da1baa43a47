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
from pathlib import Path
from typing import Any

from endoforce.jsonio import to_jsonable, write_json_atomic

__all__ = ["POINTS_DIR", "is_finished", "point_path", "read_record", "to_jsonable",
           "write_json_atomic"]

POINTS_DIR = "points"


def point_path(out_dir: str | Path, key: str) -> Path:
    return Path(out_dir) / POINTS_DIR / f"{key}.json"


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

"""Fake point functions for the study tests: they count their calls on disk (so calls in worker
processes are counted too), can fail or kill their worker on chosen points, and can sleep."""

from __future__ import annotations

import os
import time
import uuid
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from endoforce.study import StudyPoint


@dataclass(frozen=True)
class CountingPoint:
    """F_A = 1000 P0 + E_W, R_W = 40 + 10 P0 (exact, so tables can be checked)."""

    calls_dir: str
    fail_P0: tuple[float, ...] = ()
    kill_worker_P0: tuple[float, ...] = ()
    sleep_s: float = 0.0

    def __call__(self, point: StudyPoint) -> dict[str, Any]:
        Path(self.calls_dir).mkdir(parents=True, exist_ok=True)
        marker = f"{point.key}.{os.getpid()}.{uuid.uuid4().hex}"
        Path(self.calls_dir, marker).touch()
        p = point.params
        if p.P0 in self.kill_worker_P0:
            os._exit(13)
        if self.sleep_s:
            time.sleep(self.sleep_s)
        if p.P0 in self.fail_P0:
            raise RuntimeError(f"injected failure at P0={p.P0}")
        return {"outputs": {"F_A_pN": 1000.0 * p.P0 + p.E_W, "R_W_nm": 40.0 + 10.0 * p.P0},
                "curves": {}}


def calls_by_key(calls_dir: str | Path) -> dict[str, int]:
    counts: dict[str, int] = {}
    folder = Path(calls_dir)
    if not folder.is_dir():
        return counts
    for f in folder.iterdir():
        key = f.name.split(".", 1)[0]
        counts[key] = counts.get(key, 0) + 1
    return counts

"""Results of a pure computation kept on disk between processes (docs/architecture.md, "Cache"):
the condensed continuum-wall model (docs/wall.md, "Cache") and the growth body's
discretisation (docs/growth.md, "Cache").

Both depend only on a few parameters and the mesh options (their *key*): the condensed wall
(:class:`endoforce.forces.wall.continuum.ContinuumWallModel`) never on the membrane profile,
the growth discretisation (:class:`endoforce.actin.discretisation.Discretisation`) only on R_A
and the FE
options. Building either takes NGSolve's import and a meshing and an assembly in every fresh
``endoforce forces``, ``growth``, ``invert`` or ``run`` (benchmarks/RESULTS.md). Once built,
the arrays are written here as one ``.npz`` file (arrays and a JSON header, no pickles) named
by a hash of

* the key (every float written exactly, by ``float.hex``),
* the *stamp* of the code: the versions of NGSolve and numpy and the source of the modules that
  build the entry (:func:`code_stamp`),

so any change to the parameters, the code or the libraries makes a new entry, never a stale
hit. Loading returns exactly the arrays that were stored (the tests compare them bit for bit).

Folder: ``$ENDOFORCE_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/endoforce`` or
``~/.cache/endoforce``. ``ENDOFORCE_CACHE_DIR=off`` (or ``0``, ``none``, empty) turns the cache
off. A folder that cannot be written, or a file that is unreadable, truncated or of another key,
is passed over: the caller then computes as without a cache (and a bad file is rewritten).
Files appear only once complete (:func:`endoforce.jsonio.replaced_atomically`), so processes
that build the same entry at once (the workers of a study) never read a half-written file.
This module knows nothing of what it stores: :func:`fetch` takes the builder and the two
conversions to and from arrays (``ContinuumWallModel.to_arrays`` / ``from_arrays``,
``Discretisation.to_arrays`` / ``from_arrays``).
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Callable
from functools import lru_cache
from importlib import metadata
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from endoforce.jsonio import replaced_atomically

#: Environment variable naming the cache folder ("off" turns the cache off).
ENV = "ENDOFORCE_CACHE_DIR"
_OFF = {"", "0", "off", "none", "false", "no"}
#: Format of the files (bumped when how entries are stored changes).
_FORMAT = 1
T = TypeVar("T")


def cache_dir() -> Path | None:
    """The cache folder, or None when the cache is turned off (module docstring)."""
    given = os.environ.get(ENV)
    if given is not None:
        return None if given.strip().lower() in _OFF else Path(given).expanduser()
    base = os.environ.get("XDG_CACHE_HOME")
    if not base:
        try:
            base = Path.home() / ".cache"
        except (KeyError, RuntimeError):  # no home folder (e.g. a bare container user)
            return None
    return Path(base) / "endoforce"


@lru_cache(maxsize=8)
def code_stamp(*sources: str) -> str:
    """The versions of NGSolve and numpy and a hash of each source file in ``sources`` (the
    modules whose code makes the entry)."""
    parts = [f"format {_FORMAT}", f"numpy {np.__version__}"]
    try:
        parts.append(f"ngsolve {metadata.version('ngsolve')}")
    except metadata.PackageNotFoundError:  # pragma: no cover - NGSolve is a dependency
        parts.append("ngsolve ?")
    parts += [hashlib.sha256(Path(f).read_bytes()).hexdigest() for f in sources]
    return "\n".join(parts)


def key_text(key: tuple[Any, ...]) -> str:
    """The key with every float in exact hexadecimal (``repr`` of a float can round)."""
    def exact(v: Any) -> Any:
        if isinstance(v, float):
            return v.hex()
        if isinstance(v, tuple):
            return [exact(x) for x in v]
        return v
    return json.dumps([exact(v) for v in key])


def path_for(name: str, key: tuple[Any, ...], stamp: str) -> Path | None:
    """The file of entry ``key`` of kind ``name`` under ``stamp`` (None with the cache off)."""
    folder = cache_dir()
    if folder is None:
        return None
    digest = hashlib.sha256(f"{stamp}\n{key_text(key)}".encode()).hexdigest()
    return folder / f"{name}-{digest[:32]}.npz"


def entries(name: str) -> list[Path]:
    """The files of kind ``name`` in the cache folder (none with the cache off)."""
    folder = cache_dir()
    return sorted(folder.glob(f"{name}-*.npz")) if folder and folder.is_dir() else []


def load(name: str, key: tuple[Any, ...], stamp: str
         ) -> tuple[dict[str, np.ndarray], dict[str, Any]] | None:
    """(arrays, header) of the stored entry, or None: no cache, no file, a file that cannot be
    read or that holds another key."""
    path = path_for(name, key, stamp)
    if path is None or not path.is_file():
        return None
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
        header = json.loads(str(arrays.pop("header")))
    except Exception:  # noqa: BLE001 - unreadable or foreign file: computed instead
        return None
    if not isinstance(header, dict) or header.get("key") != key_text(key):
        return None
    return arrays, header


def store(name: str, key: tuple[Any, ...], stamp: str, arrays: dict[str, np.ndarray],
          header: dict[str, Any]) -> Path | None:
    """Write the entry; its path, or None if the cache is off or its folder cannot be written
    (nothing else happens then). ``header`` is plain JSON data (the key is added)."""
    path = path_for(name, key, stamp)
    if path is None:
        return None
    try:
        with replaced_atomically(path, "wb") as f:
            np.savez(f, header=np.array(json.dumps({**header, "key": key_text(key)})),
                     **arrays)
    except OSError:
        return None
    return path


def fetch(name: str, key: tuple[Any, ...], stamp: str, memory: dict[tuple[Any, ...], T],
          build: Callable[[], T],
          to_arrays: Callable[[T], tuple[dict[str, np.ndarray], dict[str, Any]]],
          from_arrays: Callable[[dict[str, np.ndarray], dict[str, Any]], T | None],
          kept: int = 16) -> tuple[T, str]:
    """(object of ``key``, where it came from): "memory" (``memory``, this process's dict of the
    ``kept`` latest), "disk" (an entry written by an earlier process; ``from_arrays`` returns
    None for a damaged one) or "built" (now, by ``build()``, then stored)."""
    if key in memory:
        return memory[key], "memory"
    got = load(name, key, stamp)
    obj, source = (None if got is None else from_arrays(*got)), "disk"
    if obj is None:
        obj, source = build(), "built"
        store(name, key, stamp, *to_arrays(obj))
    if len(memory) >= kept:
        del memory[next(iter(memory))]
    memory[key] = obj
    return obj, source

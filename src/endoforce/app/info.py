"""What ``endoforce info`` prints: versions, threads, cores and the disk cache of this
installation (docs/model.md §10).

Nothing here imports a solver on import; :func:`environment` imports NGSolve and the numeric
libraries when it is called, and a library that is missing is reported as such, not raised.
"""

from __future__ import annotations

import importlib.metadata
import os
import platform
from typing import Any

import endoforce

#: The libraries whose versions ``endoforce info`` lists (distribution names).
LIBRARIES = ("ngsolve", "numpy", "scipy", "dask", "distributed", "matplotlib", "xarray")


def _version(dist: str) -> str:
    try:
        return importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def usable_cores() -> int:
    """Cores this process may run on (its CPU affinity where the OS has one)."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # not on Linux
        return max(os.cpu_count() or 1, 1)


def ngsolve_threads() -> dict[str, Any]:
    """NGSolve's threads: ``ngsglobals.numthreads`` (configured) and the number of threads a
    ``TaskManager`` (what the growth model assembles under) actually runs."""
    try:
        import ngsolve
    except ImportError:
        return {"available": False}
    with ngsolve.TaskManager():
        in_use = int(ngsolve.GetNumThreads())
    return {"available": True, "task_manager_threads": in_use,
            "numthreads_setting": int(ngsolve.ngsglobals.numthreads)}


def blas_threads() -> list[dict[str, Any]]:
    """The BLAS/OpenMP thread pools loaded in this process (threadpoolctl), after importing
    numpy and scipy.linalg so that their BLAS is among them."""
    import numpy  # noqa: F401  (loads its BLAS)
    import scipy.linalg  # noqa: F401
    from threadpoolctl import threadpool_info

    return [{"library": p.get("internal_api", "?"), "version": p.get("version"),
             "threads": p.get("num_threads"), "path": p.get("filepath")}
            for p in threadpool_info()]


def disk_cache() -> dict[str, Any]:
    """The folder of the disk cache (docs/architecture.md, "Cache"; None when it is off), the
    number of its condensed wall models and growth discretisations, and their total size."""
    from endoforce.actin.discretisation import CACHE_NAME as GROWTH
    from endoforce.cache import cache_dir, entries
    from endoforce.forces.wall.continuum import CACHE_NAME as WALL

    folder, walls, growth = cache_dir(), entries(WALL), entries(GROWTH)
    return {"dir": None if folder is None else str(folder), "wall_models": len(walls),
            "growth_meshes": len(growth),
            "bytes": sum(f.stat().st_size for f in walls + growth)}


def environment() -> dict[str, Any]:
    """Everything ``endoforce info`` reports, as plain data."""
    return {
        "endoforce": endoforce.__version__,
        "python": f"{platform.python_version()} ({platform.python_implementation()})",
        "platform": platform.platform(),
        "libraries": {name: _version(name) for name in LIBRARIES},
        "cores_usable": usable_cores(),
        "cores_machine": os.cpu_count(),
        "ngsolve_threads": ngsolve_threads(),
        "blas": blas_threads(),
        "cache": disk_cache(),
    }


def format_environment(env: dict[str, Any]) -> list[str]:
    """``environment()`` as the lines ``endoforce info`` prints."""
    lines = [f"endoforce {env['endoforce']}", f"python {env['python']}",
             f"platform {env['platform']}"]
    lines += [f"{name} {version}" for name, version in env["libraries"].items()]
    lines.append(f"cores: {env['cores_usable']} usable of {env['cores_machine']}")
    ng = env["ngsolve_threads"]
    if ng.get("available"):
        lines.append(f"ngsolve threads: {ng['task_manager_threads']} in a TaskManager "
                     f"(ngsglobals.numthreads = {ng['numthreads_setting']})")
    else:
        lines.append("ngsolve threads: NGSolve not importable")
    if not env["blas"]:
        lines.append("blas: no thread pool found")
    for pool in env["blas"]:
        lines.append(f"blas: {pool['library']} {pool['version']}, {pool['threads']} threads "
                     f"({pool['path']})")
    cache = env["cache"]
    lines.append("cache: off" if cache["dir"] is None else
                 f"cache: {cache['dir']} ({cache['wall_models']} wall models, "
                 f"{cache['growth_meshes']} growth meshes, {cache['bytes'] / 1e6:.1f} MB)")
    return lines

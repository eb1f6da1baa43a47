"""Reading EM membrane tracings into 2-D profiles (docs/model.md §2, input formats).

File formats
------------
CSV (``.csv``): a header row with columns ``x_nm,z_nm`` and optionally ``profile_id`` (several
profiles in one file, one id per profile; rows of a profile in tracing order). Extra columns are
ignored. Lines starting with ``#`` are comments.

IMOD ``model2point`` text (``.txt``, ``.pts``, ``.dat``): whitespace-separated
``object contour x y z`` in voxels; ``voxel_nm`` converts to nm. IMOD binary model (``.mod``)
through the ``imodmodel`` package. A 3-D tracing has one contour per tomographic slice; **each open
contour becomes one profile**: its points are projected on their best-fitting plane (principal
components), so a contour drawn in a slice through the site's axis is a profile through the axis.
**Closed contours** (rings: slices across the invagination, perpendicular to its axis) are
rotationally averaged instead: each ring gives its mean radius about its centroid at its slice
height, and the rings of one object form one profile (+-R_k, z_k). Such a profile has a clear axis
only if the rings close down toward r = 0; otherwise it is skipped later with a reason saying so.

A contour too short to be a profile is not silently dropped: it is listed in
:attr:`Tracing.skipped` with its reason, as the later stages list the profiles they cannot use.
"""

from __future__ import annotations

import csv
import io
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: Fewest points a traced contour needs to become a profile.
MIN_CONTOUR_POINTS = 8
#: A contour is closed (a ring) when its end-to-start gap is below this fraction of its extent.
CLOSED_GAP_FRACTION = 0.1
#: Suffixes read as IMOD model2point text.
MODEL2POINT_SUFFIXES = (".txt", ".pts", ".dat")
#: Largest coordinate magnitude accepted, nm (1 m): beyond it a file is not a tracing, and the
#: geometry (centroids, SVD) would overflow.
MAX_COORD_NM = 1e9


class ProfileError(ValueError):
    """A profile file or tracing cannot be used; the message names the file/profile and why."""


@dataclass(frozen=True)
class TracedProfile:
    """One traced polyline through an endocytic dimple, in nm, in tracing order."""

    profile_id: str
    x_nm: np.ndarray
    z_nm: np.ndarray

    def __str__(self) -> str:
        # its id, where a message or a summary names its source (an in-memory profile of a
        # site, endoforce.app.sites), not the coordinate arrays
        return self.profile_id


@dataclass(frozen=True)
class SkippedContour:
    """A traced contour or profile left out of the mean profile, and why.

    Attributes
    ----------
    name : the contour's or profile's id (``file:objN:cM`` for IMOD tracings).
    reason : why it cannot be used, in words (e.g. "no clear axis: depth ...").
    """

    name: str
    reason: str

    def __str__(self) -> str:
        return f"{self.name}: {self.reason}"


@dataclass(frozen=True)
class Tracing:
    """The profiles read from one file and the contours of it that could not become profiles."""

    source: str
    profiles: tuple[TracedProfile, ...]
    skipped: tuple[SkippedContour, ...] = ()


def _finite(name: str, *arrays: np.ndarray) -> None:
    for a in arrays:
        if not np.all(np.isfinite(a)):
            raise ProfileError(f"{name}: contains NaN or infinite coordinates")
        if a.size and float(np.max(np.abs(a))) > MAX_COORD_NM:
            raise ProfileError(f"{name}: coordinates beyond {MAX_COORD_NM:g} nm in magnitude; "
                               "not a membrane tracing")


def _read_bytes(path: Path) -> bytes:
    if not path.exists():
        raise ProfileError(f"{path}: no such profile file")
    if not path.is_file():
        raise ProfileError(f"{path}: not a file")
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ProfileError(f"{path}: cannot read ({exc.strerror or exc})") from exc
    if not data.strip():
        raise ProfileError(f"{path}: empty profile file")
    return data


def _read_text(path: Path) -> str:
    data = _read_bytes(path)
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ProfileError(f"{path}: not a UTF-8 text file (byte 0x{data[exc.start]:02x} at "
                           f"offset {exc.start}); profile files are CSV or model2point "
                           "text, or binary .mod") from exc
    if "\x00" in text:
        raise ProfileError(f"{path}: contains NUL bytes; not a text profile file")
    if not text.strip():
        raise ProfileError(f"{path}: empty profile file")
    return text


def read_csv_profiles(path: str | Path) -> list[TracedProfile]:
    """Profiles from a CSV with columns x_nm, z_nm and optional profile_id (module docstring)."""
    path = Path(path)
    text = _read_text(path)
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise ProfileError(f"{path}: empty profile file (no data rows)")
    try:
        groups = _csv_groups(path, lines)
    except csv.Error as exc:  # e.g. an unterminated quote, a field over the size limit
        raise ProfileError(f"{path}: not a readable CSV file ({exc})") from exc
    if not groups:
        raise ProfileError(f"{path}: no data rows under the header")
    out = []
    for pid, pts in groups.items():
        arr = np.asarray(pts, dtype=float)
        _finite(f"{path} profile {pid!r}", arr)
        out.append(TracedProfile(pid, arr[:, 0], arr[:, 1]))
    return out


def _csv_groups(path: Path, lines: list[str]) -> dict[str, list[tuple[float, float]]]:
    reader = csv.DictReader(io.StringIO("\n".join(lines)))
    fields = [f.strip() for f in (reader.fieldnames or [])]
    reader.fieldnames = fields
    missing = [c for c in ("x_nm", "z_nm") if c not in fields]
    if missing:
        shown = ", ".join(repr(f) for f in fields[:8]) + (", ..." if len(fields) > 8 else "")
        raise ProfileError(f"{path}: missing column(s) {', '.join(missing)}; found "
                           f"{shown or 'none'} (need x_nm, z_nm[, profile_id])")
    groups: dict[str, list[tuple[float, float]]] = {}
    for lineno, row in enumerate(reader, start=2):
        pid = (row.get("profile_id") or "profile").strip()
        try:
            x, z = float(row["x_nm"]), float(row["z_nm"])
        except (TypeError, ValueError) as exc:
            raise ProfileError(f"{path}: data row {lineno}: x_nm/z_nm not numbers "
                               f"({row.get('x_nm')!r:.40}, {row.get('z_nm')!r:.40})") from exc
        groups.setdefault(pid, []).append((x, z))
    return groups


def _is_closed(pts: np.ndarray) -> bool:
    extent = float(np.max(np.ptp(pts, axis=0)))
    return extent > 0 and float(np.linalg.norm(pts[-1] - pts[0])) < CLOSED_GAP_FRACTION * extent


def contour_groups(obj: np.ndarray, cont: np.ndarray, xyz: np.ndarray, stem: str
                   ) -> Iterator[tuple[int, str, np.ndarray]]:
    """Each (object, contour) of IMOD points, in order, as its object id, its name
    ``stem:objO:cC`` and its points (rows of ``xyz``)."""
    for o, c in sorted(set(zip(obj.tolist(), cont.tolist(), strict=True))):
        yield int(o), f"{stem}:obj{int(o)}:c{int(c)}", xyz[(obj == o) & (cont == c)]


def contours_to_tracing(stem: str, obj: np.ndarray, cont: np.ndarray,
                        xyz_nm: np.ndarray, source: str | None = None) -> Tracing:
    """2-D profiles from 3-D contours: one per open contour (projected on its principal plane),
    one rotational average per object of closed rings (module docstring).

    Contours with fewer than :data:`MIN_CONTOUR_POINTS` points are listed as skipped.
    ``stem`` names the contours (``stem:objN:cM``), ``source`` (default ``stem``) the file in
    error messages.
    """
    where = stem if source is None else source
    _finite(where, xyz_nm)
    _finite(f"{where} (object/contour ids)", np.asarray(obj, dtype=float),
            np.asarray(cont, dtype=float))
    out = []
    skipped = []
    rings: dict[int, list[tuple[float, float]]] = {}
    for o, name, pts in contour_groups(obj, cont, xyz_nm, stem):
        if len(pts) < MIN_CONTOUR_POINTS:
            skipped.append(SkippedContour(name, f"only {len(pts)} points; a contour needs at "
                                                f"least {MIN_CONTOUR_POINTS}"))
            continue
        centre = pts.mean(axis=0)
        centred = pts - centre
        _, _, vt = np.linalg.svd(centred, full_matrices=False)
        if _is_closed(pts):
            radius = float(np.mean(np.linalg.norm(centred - np.outer(centred @ vt[2], vt[2]),
                                                  axis=1)))
            rings.setdefault(int(o), []).append((radius, float(centre @ vt[2])))
            continue
        u, v = centred @ vt[0], centred @ vt[1]
        out.append(TracedProfile(name, u, v))
    for o, ring in rings.items():
        ring.sort(key=lambda rz: rz[0])
        R = np.array([rz[0] for rz in ring])
        z = np.array([rz[1] for rz in ring])
        out.append(TracedProfile(f"{stem}:obj{o}:rings", np.concatenate([-R[::-1], R]),
                                 np.concatenate([z[::-1], z])))
    if not out:
        raise ProfileError(f"{where}: no contour with at least {MIN_CONTOUR_POINTS} points")
    return Tracing(stem, tuple(out), tuple(skipped))


def _check_voxel(path: Path, voxel_nm: float | None) -> float:
    if voxel_nm is None or not np.isfinite(voxel_nm) or voxel_nm <= 0:
        raise ProfileError(f"{path}: model2point coordinates are in voxels; give a positive "
                           f"voxel size in nm (--voxel-nm, or voxel_nm in a study), "
                           f"got {voxel_nm!r}")
    return float(voxel_nm)


def _model2point_tracing(path: Path, voxel_nm: float | None) -> Tracing:
    obj, cont, xyz = _model2point_points(path, voxel_nm)
    return contours_to_tracing(path.stem, obj, cont, xyz, source=str(path))


def _model2point_points(path: Path, voxel_nm: float | None
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    voxel = _check_voxel(path, voxel_nm)
    text = _read_text(path)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # "input contained no data": below
            data = np.loadtxt(io.StringIO(text), ndmin=2)
    except ValueError as exc:
        raise ProfileError(f"{path}: not a model2point table of numbers "
                           f"({str(exc)[:120]})") from exc
    if data.shape[0] == 0:
        raise ProfileError(f"{path}: no data rows (model2point: object contour x y z)")
    if data.shape[1] < 5:
        raise ProfileError(f"{path}: expected 5 columns 'object contour x y z', "
                           f"found {data.shape[1]}")
    _finite(str(path), data[:, 2:5])
    return data[:, 0], data[:, 1], data[:, 2:5] * voxel


def _imod_tracing(path: Path, voxel_nm: float | None) -> Tracing:
    obj, cont, xyz = _imod_points(path, voxel_nm)
    return contours_to_tracing(path.stem, obj, cont, xyz, source=str(path))


def _imod_points(path: Path, voxel_nm: float | None
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    from endoforce.forces.imod import ImodError, read_imod_points

    if voxel_nm is not None and (not np.isfinite(voxel_nm) or voxel_nm <= 0):
        raise ProfileError(f"{path}: voxel size must be a positive number of nm, "
                           f"got {voxel_nm!r}")
    try:
        obj, cont, xyz = read_imod_points(_read_bytes(path))
    except ImodError as exc:
        raise ProfileError(f"{path}: {exc}") from exc
    _finite(str(path), xyz)
    return obj, cont, xyz * (1.0 if voxel_nm is None else voxel_nm)


def read_contour_points(path: str | Path, voxel_nm: float | None = None
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The 3-D points of an IMOD tracing (model2point text or .mod), in nm, in tracing order:
    (object ids, contour ids, xyz), with nothing projected away (the stacked slices of
    :mod:`endoforce.forces.meridian.stacked`). ``voxel_nm`` as :func:`read_tracing`."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (*MODEL2POINT_SUFFIXES, ".mod"):
        raise ProfileError(f"{path}: stacked slices are read from IMOD tracings (.txt/.pts "
                           f"model2point or .mod), not {suffix!r}")
    obj, cont, xyz = (_model2point_points if suffix != ".mod" else _imod_points)(path, voxel_nm)
    _finite(f"{path} (object/contour ids)", np.asarray(obj, dtype=float),
            np.asarray(cont, dtype=float))
    return obj, cont, xyz


def read_tracing(path: str | Path, voxel_nm: float | None = None) -> Tracing:
    """Read a profile file by its suffix: .csv, .txt/.pts/.dat (model2point), .mod (IMOD).

    Parameters
    ----------
    path : the file.
    voxel_nm : voxel size in nm; required for model2point text, optional for .mod (default 1),
        ignored for CSV (already in nm).

    Returns
    -------
    Tracing : its profiles and the contours that are too short to be one.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".csv":
        return Tracing(str(path), tuple(read_csv_profiles(path)))
    if suffix in MODEL2POINT_SUFFIXES:
        return _relabel(_model2point_tracing(path, voxel_nm), path)
    if suffix == ".mod":
        return _relabel(_imod_tracing(path, voxel_nm), path)
    raise ProfileError(f"{path}: unknown profile format {suffix!r} (use .csv, .txt/.pts "
                       "model2point, or .mod)")


def _relabel(tracing: Tracing, path: Path) -> Tracing:
    return Tracing(str(path), tracing.profiles, tracing.skipped)


def read_model2point(path: str | Path, voxel_nm: float) -> list[TracedProfile]:
    """Profiles from an IMOD ``model2point`` text export (object contour x y z, voxels)."""
    return list(_model2point_tracing(Path(path), voxel_nm).profiles)


def read_imod_model(path: str | Path, voxel_nm: float | None = None) -> list[TracedProfile]:
    """Profiles from a binary IMOD model (.mod) via ``imodmodel``; voxel size 1 nm unless
    given."""
    return list(_imod_tracing(Path(path), voxel_nm).profiles)


def read_profiles(path: str | Path, voxel_nm: float | None = None) -> list[TracedProfile]:
    """The profiles of a file (:func:`read_tracing` without the skipped contours)."""
    return list(read_tracing(path, voxel_nm).profiles)

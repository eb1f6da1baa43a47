"""Binary IMOD models (``.mod``) read safely through ``imodmodel`` (docs/model.md §2).

``imodmodel`` parses a model chunk by chunk and trusts every count in it: on a file that ends
before its ``IEOF`` marker it reads an empty chunk name forever, and a corrupt point count makes
it build a format string of that many fields. So the bytes are first walked here the way
``imodmodel.parsers.parse_model`` reads them, checking only that each chunk fits in the file;
then ``imodmodel`` parses them from a reader that raises at the end of the data instead of
returning nothing. Every failure is an :class:`ImodError` saying what is wrong (the reader in
:mod:`endoforce.forces.tracings` adds the file name).
Layout: https://bio3d.colorado.edu/imod/doc/binspec.html
"""

from __future__ import annotations

import io
import struct

import numpy as np


class ImodError(ValueError):
    """The bytes are not a complete, parseable IMOD model with contour points."""

#: Chunks whose 4-byte size is followed by a fixed-layout body that imodmodel reads whatever the
#: size says (their spec name in imodmodel's ModFileSpecification).
_FIXED_BODY = {b"IMAT": "IMAT", b"MINX": "MINX", b"SLAN": "SLAN"}
#: General-storage chunks: a size, then size/12 entries of 12 bytes.
_STORAGE = (b"MOST", b"OBST", b"COST", b"MEST")


class _StrictReader(io.BytesIO):
    """A byte reader whose ``read(n)`` raises EOFError when fewer than n bytes are left."""

    def read(self, n: int | None = -1) -> bytes:
        data = super().read(n)
        if n is not None and n >= 0 and len(data) < n:
            raise EOFError(f"needs {n} bytes at offset {self.tell() - len(data)}, "
                           f"{len(data)} left")
        return data


def _spec_size(name: str) -> int:
    from imodmodel.binary_specification import ModFileSpecification

    return struct.calcsize(">" + "".join(getattr(ModFileSpecification, name).values()))


def layout_problem(data: bytes) -> str | None:
    """Why ``data`` is not a complete IMOD model, in words, or None when every chunk fits."""
    if not data.startswith(b"IMOD"):
        return "not an IMOD binary model (it does not start with 'IMOD')"
    n = len(data)
    pos = _spec_size("ID") + _spec_size("MODEL_HEADER")
    last_psize = 0

    def int_at(p: int, signed: bool = True) -> int:
        return int.from_bytes(data[p:p + 4], "big", signed=signed)

    while True:
        if pos + 4 > n:
            return "truncated: it ends before the IEOF end marker"
        tag = data[pos:pos + 4]
        pos += 4
        if tag == b"IEOF":
            return None
        if tag == b"OBJT":
            pos += _spec_size("OBJECT_HEADER")
        elif tag == b"CONT":
            if pos + 4 > n:
                return "truncated inside a contour header"
            last_psize = max(int_at(pos), 0)
            pos += _spec_size("CONTOUR_HEADER") + 12 * last_psize
        elif tag == b"MESH":
            if pos + 8 > n:
                return "truncated inside a mesh header"
            vsize, lsize = max(int_at(pos), 0), max(int_at(pos + 4), 0)
            pos += _spec_size("MESH_HEADER") + 12 * vsize + 4 * lsize
        elif tag in _FIXED_BODY:
            pos += 4 + _spec_size(_FIXED_BODY[tag])
        elif tag == b"SIZE":
            pos += 4 + 4 * last_psize
        else:  # general storage and unknown chunks: skip their stated size
            if pos + 4 > n:
                return f"truncated inside a {tag!r} chunk"
            pos += 4 + int_at(pos, signed=False)
        if pos > n:
            return f"truncated or corrupt: a {tag.decode('latin-1')!r} chunk runs past the end"


def read_imod_points(data: bytes) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(object ids, contour ids, xyz) of every contour point of the model in ``data``.

    Raises
    ------
    ImodError
        The bytes are not a complete, parseable IMOD model, or it has no contour points.
    """
    problem = layout_problem(data)
    if problem is not None:
        raise ImodError(problem)
    from imodmodel.parsers import parse_model

    try:
        model = parse_model(_StrictReader(data))
    # imodmodel validates with pydantic and unpacks with struct; a corrupt model makes it raise
    # ValidationError, struct.error, UnicodeDecodeError, IndexError (a contour before any
    # object), ValueError, EOFError (our reader) and more: it has no error type of its own, so
    # everything it raises while parsing means "corrupt file". Its text (pydantic's, with URLs)
    # is kept on the chained exception, not shown.
    except Exception as exc:
        raise ImodError(f"corrupt IMOD model (imodmodel cannot parse it: "
                        f"{type(exc).__name__})") from exc
    obj, cont, xyz = [], [], []
    for o, ob in enumerate(model.objects):
        for c, contour in enumerate(ob.contours):
            pts = np.asarray(contour.points, dtype=float).reshape(-1, 3)
            obj.append(np.full(len(pts), o))
            cont.append(np.full(len(pts), c))
            xyz.append(pts)
    if not xyz or sum(len(p) for p in xyz) == 0:
        raise ImodError("the IMOD model has no contour points")
    return np.concatenate(obj), np.concatenate(cont), np.concatenate(xyz)

"""One ``.vtu`` file of finite-element fields, written by NGSolve's ``VTKOutput`` (docs/model.md
§10, "ParaView export").

``VTKOutput`` evaluates the fields on each (optionally subdivided) element, with the element's
own points, so a field that jumps between elements (a stress) keeps its jump. It writes the
arrays as raw appended binary; some readers mislocate such arrays (meshio 5 matches arrays by
offset after rewriting the offsets, and two can coincide), so the file is re-encoded here with
every array inline as base64 ("binary" format, the same VTK XML ParaView reads). Light: NGSolve
is imported by the caller that owns the mesh.
"""

from __future__ import annotations

import base64
import re
from pathlib import Path
from typing import Any

_APPENDED = re.compile(rb'<AppendedData encoding="raw">\s*_')
_ARRAY = re.compile(r'(<DataArray [^>]*?)format="appended" offset="(\d+)">\s*</DataArray>')


def write_vtu(mesh: Any, fields: dict[str, Any], path: str | Path, *, subdivision: int = 0,
              elements: Any = None) -> Path:
    """Write ``fields`` (name -> NGSolve CoefficientFunction) on ``mesh`` to ``path`` (.vtu).

    Parameters
    ----------
    mesh : the NGSolve mesh (reference configuration: no deformation set).
    fields : point fields, evaluated per element at the (subdivided) element's points.
    path : file to write; ``.vtu`` is appended when missing.
    subdivision : bisections of each element in each direction (P``k`` fields: k - 1).
    elements : an NGSolve ``BitArray`` over the volume elements to write (default: all).

    Returns
    -------
    The path written.
    """
    import ngsolve as ng

    path = Path(path)
    path = path if path.suffix == ".vtu" else path.with_name(path.name + ".vtu")
    path.parent.mkdir(parents=True, exist_ok=True)
    out = ng.VTKOutput(mesh, coefs=list(fields.values()), names=list(fields),
                       filename=str(path.with_suffix("")), subdivision=subdivision,
                       same_type_subdivision=True)
    if elements is None:
        out.Do()
    else:
        out.Do(drawelems=elements)
    _inline_appended(path)
    return path


def _inline_appended(path: Path) -> None:
    """Rewrite the raw appended arrays of a VTK XML file as inline base64 arrays."""
    raw = path.read_bytes()
    found = _APPENDED.search(raw)
    if found is None:
        return
    data = raw[found.end():raw.rindex(b"</AppendedData>")]
    head = raw[:found.start()].decode()

    def inline(match: re.Match) -> str:
        offset = int(match.group(2))
        # each block: a UInt32 byte count (VTK's default header_type), then the bytes
        size = int.from_bytes(data[offset:offset + 4], "little")
        block = base64.b64encode(data[offset:offset + 4 + size]).decode()
        return f'{match.group(1)}format="binary">{block}</DataArray>'

    path.write_text(_ARRAY.sub(inline, head) + "</VTKFile>\n")

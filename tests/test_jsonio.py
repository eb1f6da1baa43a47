"""Files written atomically (endoforce.jsonio): summary.json, study records, cache entries."""

import json
import os
import stat

import numpy as np
import pytest

from endoforce.jsonio import replaced_atomically, write_json_atomic


def test_a_json_file_has_the_permissions_of_a_plain_open(tmp_path):
    """mkstemp makes owner-only files; a summary.json must be readable as a plain open()
    would leave it (e.g. by a lab's group), i.e. 0o666 less the umask."""
    umask = os.umask(0o022)
    try:
        path = write_json_atomic(tmp_path / "summary.json", {"F_A_pN": np.float64(2787.4)})
    finally:
        os.umask(umask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o644
    assert json.loads(path.read_text()) == {"F_A_pN": 2787.4}
    assert [p.name for p in tmp_path.iterdir()] == ["summary.json"]


def test_an_error_while_writing_leaves_the_old_file_and_no_temporary(tmp_path):
    path = tmp_path / "record.json"
    path.write_text("old")
    with pytest.raises(RuntimeError), replaced_atomically(path) as fh:
        fh.write("half of the new")
        raise RuntimeError("disk full")
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["record.json"]

"""The console command (endoforce.entry:main): the command's exit status and complete files,
although it leaves without the interpreter's teardown."""

import json
import subprocess
import sys

import pytest

from endoforce.entry import exit_status


def _endoforce(*args, cwd):
    return subprocess.run([sys.executable, "-m", "endoforce.entry", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=300)


def test_a_finished_command_leaves_its_files_complete(tmp_path):
    res = _endoforce("forces", "--no-figures", "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["F_A_pN"] == pytest.approx(2787.4, abs=0.5)
    rows = (tmp_path / "out" / "forces.csv").read_text().splitlines()
    assert len(rows) > 100 and rows[-1].count(",") == rows[0].count(",")
    assert "wrote" in res.stdout + res.stderr  # the log reached the terminal


def test_a_usage_error_keeps_its_exit_status(tmp_path):
    res = _endoforce("forces", "--no-such-option", cwd=tmp_path)
    assert res.returncode == 2
    assert "No such option" in res.stderr


@pytest.mark.parametrize(("code", "status"), [(None, 0), (0, 0), (3, 3), ("a message", 1)])
def test_exit_status_follows_systemexit(code, status, capsys):
    assert exit_status(code) == status
    assert ("a message" in capsys.readouterr().err) == isinstance(code, str)

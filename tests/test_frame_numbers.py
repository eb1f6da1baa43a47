"""docs/referee.md's growth-frame section (issue 24 item 3) quotes the fits in both growth
frames as the code produces them now (scripts/frame_numbers.py)."""

import runpy
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "scripts" / "frame_numbers.py"


@pytest.mark.slow
def test_frame_numbers_are_regenerated_from_the_code(capsys, tmp_path):
    """Two fits (material ~5 s, membrane ~40-50 s on the 2-core machine) and two regrowths."""
    main = runpy.run_path(str(SCRIPT), run_name="frame_numbers")["main"]
    stale = main(["--check", "--cache", str(tmp_path / "frame")])
    assert stale == 0, ("docs/referee.md is stale; run .venv/bin/python "
                        "scripts/frame_numbers.py:\n" + capsys.readouterr().out)

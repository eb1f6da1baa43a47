"""The numbers docs/surfaces.md quotes are the ones the code produces now (no stale numbers)."""

import runpy
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "surfaces_numbers.py"


@pytest.mark.slow
def test_surfaces_numbers_are_regenerated_from_the_code(capsys):
    main = runpy.run_path(str(SCRIPT), run_name="surfaces_numbers")["main"]
    stale = main(["--check"])
    assert stale == 0, ("docs/surfaces.md is stale; run .venv/bin/python "
                        "scripts/surfaces_numbers.py:\n" + capsys.readouterr().out)

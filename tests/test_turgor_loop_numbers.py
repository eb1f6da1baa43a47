"""The closed loop under turgor that docs/anydepth.md quotes is what the code produces now."""

import runpy
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "turgor_loop_numbers.py"


@pytest.mark.slow
def test_turgor_loop_numbers_are_regenerated_from_the_code(capsys):
    main = runpy.run_path(str(SCRIPT), run_name="turgor_loop_numbers")["main"]
    stale = main(["--check"])
    assert stale == 0, ("docs/anydepth.md is stale; run .venv/bin/python "
                        "scripts/turgor_loop_numbers.py:\n" + capsys.readouterr().out)

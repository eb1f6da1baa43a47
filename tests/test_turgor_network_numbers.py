"""docs/model.md's "The paper's network at yeast turgor" (§9) quotes what the code produces now:
the closed loop's coated forward shapes, the deep fits of their pull, the pull's patch and the
verdict (no stale numbers)."""

import runpy
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "turgor_network_numbers.py"


@pytest.mark.slow
def test_turgor_network_numbers_are_regenerated_from_the_code(capsys, tmp_path):
    """Three deep fits and four forward continuations (a minute or two on one core)."""
    main = runpy.run_path(str(SCRIPT), run_name="turgor_network_numbers")["main"]
    stale = main(["--check", "--cache", str(tmp_path / "fits")])
    assert stale == 0, ("docs/model.md is stale; run .venv/bin/python "
                        "scripts/turgor_network_numbers.py:\n" + capsys.readouterr().out)

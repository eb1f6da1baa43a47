"""The numbers docs/deepnetwork.md quotes are the ones the code produces now (no stale numbers)."""

import runpy
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "deep_network_numbers.py"


@pytest.mark.slow
def test_deep_network_numbers_are_regenerated_from_the_code(capsys):
    main = runpy.run_path(str(SCRIPT), run_name="deep_network_numbers")["main"]
    stale = main(["--check"])
    assert stale == 0, ("docs/deepnetwork.md is stale; run .venv/bin/python "
                        "scripts/deep_network_numbers.py:\n" + capsys.readouterr().out)

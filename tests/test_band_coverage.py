"""The band coverage docs/anydepth.md quotes is the one the code produces now: a few seeds of
benchmarks/band_coverage.json recomputed, and the table rendered from the JSON."""

import runpy
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "band_coverage.py"


@pytest.mark.slow
def test_band_coverage_is_regenerated_from_the_code(capsys):
    main = runpy.run_path(str(SCRIPT), run_name="band_coverage")["main"]
    stale = main(["--check"])
    assert stale == 0, ("benchmarks/band_coverage.json or docs/anydepth.md is stale; see "
                        "scripts/band_coverage.py:\n" + capsys.readouterr().out)

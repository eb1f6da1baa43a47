"""The documentation site builds with warnings as errors, tutorials executed (docs/index.md)."""

from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
NEEDED = ("mkdocs", "material", "mkdocstrings_handlers.python", "mkdocs_gallery")


def _missing() -> list[str]:
    return [name for name in NEEDED if importlib.util.find_spec(name.split(".")[0]) is None
            or importlib.util.find_spec(name) is None]


@pytest.mark.slow
@pytest.mark.skipif(bool(_missing()), reason="the docs extra is not installed "
                    "(pip install -e '.[docs]'): missing " + ", ".join(_missing()))
def test_site_builds_strictly_with_every_tutorial_executed(tmp_path):
    # a copy of the sources, so that the gallery runs every tutorial (it skips the ones whose
    # output in docs/generated/ is current) and nothing is written into the checkout
    work = tmp_path / "repo"
    work.mkdir()
    shutil.copy(REPO / "mkdocs.yml", work)
    shutil.copytree(REPO / "docs", work / "docs", ignore=shutil.ignore_patterns("generated"))
    (work / "src").symlink_to(REPO / "src")
    (work / "tests").mkdir()
    (work / "tests" / "data").symlink_to(REPO / "tests" / "data")
    (work / "presets").symlink_to(REPO / "presets")  # tutorial 2's wall-free preset
    env = dict(os.environ, NO_MKDOCS_2_WARNING="1",
               PYTHONPATH=os.pathsep.join([str(REPO / "src"), os.environ.get("PYTHONPATH", "")]))
    site = tmp_path / "site"
    proc = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict",
                           "--site-dir", str(site)], cwd=work, env=env, capture_output=True,
                          text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-5000:]
    assert "successfully executed 4 out of 4" in proc.stderr
    for page in ("index.html", "api/stages/index.html", "cli/index.html",
                 "generated/tutorials/tut04_growth_inversion/index.html"):
        assert (site / page).is_file(), page
    cli = (site / "cli" / "index.html").read_text()
    for command in ("run", "forces", "growth", "invert", "study"):
        assert f"endoforce {command} [OPTIONS]" in cli, command


def test_docstring_adapter_reads_name_colon_description_entries():
    pytest.importorskip("griffe", reason="the docs extra is not installed (griffe)")
    sys.path.insert(0, str(REPO / "docs" / "_ext"))
    try:
        from griffe_endoforce import rewrite
    finally:
        sys.path.remove(str(REPO / "docs" / "_ext"))
    doc = ("Solve, see :func:`~endoforce.forces.balance.compute_forces`.\n\nParameters\n"
           "----------\nr_nm, w_nm : the profile, nm;\n    on one grid.\nparams : model "
           "parameters.\n\nReturns\n-------\nStudyResult. On Ctrl-C the points\nare kept.\n")
    assert rewrite(doc) == (
        "Solve, see `endoforce.forces.balance.compute_forces`.\n\nParameters\n----------\n"
        "r_nm\n    the profile, nm;\n    on one grid.\nw_nm\n    the profile, nm;\n"
        "    on one grid.\nparams\n    model parameters.\n\nReturns\n-------\nStudyResult\n"
        "    On Ctrl-C the points\n    are kept.\n")
    assert rewrite("A result.\n\nforces : the forces stage.\n", frozenset({"forces"})) == (
        "A result.\n\n- `forces`: the forces stage.\n")

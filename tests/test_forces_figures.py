"""The figures of ``endoforce forces`` (profile, coat force, force balance, membrane force):
fixed margins that hold every label, and drawn without scipy (docs/architecture.md,
"Drawing without scipy")."""

import pickle
import subprocess
import sys

import pytest
from tests.conftest import EXAMPLE_PROFILES, SHARED_DATA
from tests.layout import assert_laid_out

from endoforce.app.background import _build
from endoforce.app.stages import forces
from endoforce.params import Params

TOMO14 = SHARED_DATA / "Membrane_2018June_Tomo14_Early_Invagination.txt"
#: The figures laid out with fixed margins (endoforce.app.plots.fixed_margins), and their axes.
FIXED = {"forces.png": 2, "coat_force.png": 1, "profile.png": 1, "membrane_force.png": 2}

CASES = {
    "baseline": dict(params=Params()),
    # traced halves in grey behind the mean, and the spring bed's curve in the legend
    "traced": dict(params=Params(), profiles=[EXAMPLE_PROFILES]),
    # a real tomogram's 176 nm Gaussian (it sits on its bound): long tick labels
    "tomo14": dict(params=Params(), profiles=[TOMO14], voxel_nm=1.0, profile_fit="gaussian",
                   wall="spring"),
    # four times the turgor and a coat four times as stiff: larger numbers on the force axes
    "strong": dict(params=Params().replace(P0=2.0, kappa_CGP=4 * Params().kappa_CGP)),
    # the one balance on the paper's graph without a wall: f_A pulls everywhere, no R_W
    "no-wall": dict(params=Params(), wall="none", coat="full", force_direction="axial"),
    # a traced meridian one axisymmetric fit does not describe (stopped): two title lines
    "stopped": dict(params=Params(), profiles=[TOMO14], voxel_nm=1.0, profile_fit="spline",
                    wall="none"),
}
#: The figures of a membrane that is not a graph, drawn with fixed margins.
FIXED_ANY_DEPTH = {"membrane_force.png": 2}


@pytest.fixture(scope="module", params=sorted(CASES))
def jobs(request, tmp_path_factory):
    run = forces(**CASES[request.param])
    return run.figure_jobs(tmp_path_factory.mktemp(request.param))


def test_every_fixed_margin_figure_holds_its_labels(jobs):
    drawn = [j for j in jobs if j.path.name in FIXED]
    graph = "forces.png" in {j.path.name for j in jobs}
    assert {j.path.name for j in drawn} == set(FIXED if graph else FIXED_ANY_DEPTH)
    for j in drawn:
        fig = _build(j.figure)(*j.args)
        assert fig.get_layout_engine() is None and not j.save_kwargs, j.path.name
        assert_laid_out(fig, n_axes=FIXED[j.path.name])


def test_a_stopped_site_says_so_on_its_membrane_force_figure(jobs):
    """membrane_force.png carries the forces stage's status when it is not converged, and only
    then: on Tomo14, the spline meridian (the site is not a surface of revolution) and the
    Gaussian graph (on its bound) are both stopped."""
    j = next(j for j in jobs if j.path.name == "membrane_force.png")
    title = _build(j.figure)(*j.args).axes[0].get_title()
    case = j.path.parent.name  # tmp_path_factory.mktemp(case): "<case>0"
    stopped = case.startswith(("stopped", "tomo14"))  # the two fits that stop on Tomo14
    assert j.args[2] == ("stopped" if stopped else "converged"), (case, j.args[2])
    assert ("forces stopped: see summary.json" in title) == stopped, title


def test_the_figures_are_drawn_without_scipy(jobs, tmp_path):
    """What the background process imports to draw them: matplotlib, numpy, endoforce's
    result and figure modules, no scipy (0.4 s of every drawing process's start)."""
    code = ("import pickle, sys\n"
            "from endoforce.app.background import draw_jobs\n"
            "failures = draw_jobs(pickle.loads(sys.stdin.buffer.read()))\n"
            "print(failures, sorted(m for m in sys.modules if m.split('.')[0] == 'scipy'))\n")
    res = subprocess.run([sys.executable, "-c", code], input=pickle.dumps(jobs),
                         capture_output=True, check=True)
    assert res.stdout.decode().split() == ["[]", "[]"]
    assert all(j.path.stat().st_size > 1000 for j in jobs)

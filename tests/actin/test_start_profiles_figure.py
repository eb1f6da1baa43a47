"""The Fig. A5 figure (start-profile family against f_A) is drawn from plain results."""

import numpy as np
from matplotlib.figure import Figure

from endoforce.actin.profiles import atan_profile, tanh_profile
from endoforce.actin.result import GrowthResult
from endoforce.app.actin_figures import start_profiles_figure
from endoforce.app.plots import save


def _result(f: np.ndarray, r: np.ndarray, t: float) -> GrowthResult:
    return GrowthResult(r_nm=r, f_sim_mpa=f, f_sim_ref_mpa=f, face_R_nm=r, face_x_nm=r, t=t)


def test_start_profiles_figure_draws_every_start_and_the_target(tmp_path):
    r = np.linspace(0.0, 100.0, 101)
    f_A = -0.5 * np.exp(-(r / 30.0) ** 2) + 0.1 * np.exp(-((r - 60.0) / 10.0) ** 2)
    runs = [(name, g(r), _result(f_A * k, r, 4.0 + k))
            for name, g, k in (("tanh", tanh_profile(), 0.9), ("atan", atan_profile(), 1.1))]
    fig = start_profiles_figure(r, f_A, runs)
    assert isinstance(fig, Figure)
    ax_g, ax_f = fig.axes[:2]
    assert len(ax_g.lines) == 2 and len(ax_f.lines) == 4  # 2 runs, f_A and the zero line
    np.testing.assert_allclose(ax_f.lines[2].get_ydata(), f_A)
    path = save(fig, tmp_path / "fig_a5.png")
    assert path.stat().st_size > 10_000

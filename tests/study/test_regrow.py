"""The regrow stage: the paper's Table A2 as defined (fixed baseline profile regrown)."""

import numpy as np
import pytest

from endoforce.study import StudyError, load_study
from endoforce.study.regrow import fixed_profile


def _spec(**regrow):
    return {"study": {"name": "a2", "run": ["forces", "regrow"],
                      "outputs": ["regrow_E_A_linear", "regrow_E_A", "regrow_E_A_fixed_q"]},
            "regrow": regrow, "vary": {"Z_p": [20.0, 30.0]}}


def test_regrow_table_is_checked():
    with pytest.raises(StudyError, match=r"unknown key in \[regrow\] 'h_face'"):
        load_study(_spec(h_face=2.0))
    with pytest.raises(StudyError, match=r"\[regrow\] method='newton' is not one of"):
        load_study(_spec(method="newton"))
    with pytest.raises(StudyError, match=r"unknown key in \[regrow\] 'linear'"):
        load_study(_spec(linear=True))  # the stage runs both columns


def test_regrow_options_are_part_of_the_key_only_when_it_runs():
    a = load_study(_spec()).points()[0]
    b = load_study(_spec(h_face_nm=1.5)).points()[0]
    assert a.key != b.key
    forces_only = load_study({"study": {"name": "f"}, "vary": {"Z_p": [20.0, 30.0]}})
    assert "regrow" not in forces_only.points()[0].identity()


def test_fixed_profile_is_continued_at_its_edge():
    # a larger network (R_A 150, 200 nm) sees the baseline profile's edge value beyond 100 nm
    g = fixed_profile(np.array([0.0, 50.0, 100.0]), np.array([0.0, 0.5, 1.0]))
    assert g(np.array([25.0, 150.0, 200.0])) == pytest.approx([0.25, 1.0, 1.0])


@pytest.mark.slow
def test_baseline_regrown_with_its_fitted_growth_gives_back_the_fit():
    # at the baseline, the fixed-q column is the baseline fit itself: the same E_A (to 1e-3)
    from endoforce import inverse
    from endoforce.forces.balance import compute_forces
    from endoforce.params import Params
    from endoforce.study.regrow import run_regrow

    forces = compute_forces(Params())
    fit = inverse.invert(forces.r_nm, forces.f_A_mpa, forces.params)
    linear = inverse.invert(forces.r_nm, forces.f_A_mpa, forces.params, linear=True)
    out = run_regrow(forces, {})
    assert out["regrow_E_A_fixed_q"] == pytest.approx(fit.E_A, abs=1e-3)
    assert out["regrow_E_A_linear"] == pytest.approx(linear.E_A, abs=1e-3)

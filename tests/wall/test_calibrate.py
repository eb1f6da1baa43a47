"""BETA_DEFAULT calibration (docs/model.md §9, docs/calibration.md)."""

import pytest

from endoforce.app.calibrate import main, write_beta_default
from endoforce.forces.calibrate import calibrate_beta
from endoforce.params import BETA_CALIBRATED, BETA_DEFAULT


def test_shipped_beta_is_the_calibrated_one():
    """Re-running the calibration reproduces the shipped value and R_W = 48 nm."""
    cal = calibrate_beta()
    assert BETA_CALIBRATED
    assert cal.R_W_nm == pytest.approx(48.0, abs=1e-4)
    assert cal.beta_per_nm2 == pytest.approx(BETA_DEFAULT, rel=1e-5)
    assert cal.F_A_pN == pytest.approx(2800.0, rel=0.10)


def test_bracket_without_a_root_is_reported():
    with pytest.raises(RuntimeError, match="widen the bracket"):
        calibrate_beta(bracket=(3e-3, 5e-3))


def test_write_changes_only_the_beta_lines(tmp_path):
    src = tmp_path / "params.py"
    src.write_text("A = 1\nBETA_DEFAULT = 2.0e-3\nBETA_CALIBRATED = False\nB = 2\n")
    write_beta_default(2.047e-3, src)
    assert src.read_text() == "A = 1\nBETA_DEFAULT = 2.047000e-03\nBETA_CALIBRATED = True\nB = 2\n"


def test_command_prints_json(capsys):
    assert main(["--target", "48"]) == 0
    assert '"beta_per_nm2"' in capsys.readouterr().out

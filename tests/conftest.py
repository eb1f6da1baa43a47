"""Shared fixtures."""

from pathlib import Path

import numpy as np
import pytest

from endoforce.params import Params

REPO = Path(__file__).resolve().parents[1]
SHARED_DATA = REPO.parent / "shared" / "data" / "actincme"
EXAMPLE_PROFILES = REPO / "examples" / "synthetic_profiles.csv"


@pytest.fixture
def params() -> Params:
    return Params()


@pytest.fixture
def r_grid() -> np.ndarray:
    return np.linspace(0.0, 100.0, 1001)

"""The growth body's discretisation as plain arrays, in memory and on disk between processes
(actin/discretisation.py, endoforce.cache; docs/growth.md "Cache")."""

import dataclasses
import os
import subprocess
import sys

import numpy as np
import pytest

from endoforce import cache
from endoforce.actin import discretisation as dz
from endoforce.actin.fe import FEBody
from endoforce.actin.forward import GrowthModel, discretisation_for
from endoforce.actin.options import GrowthOptions, Stop
from endoforce.actin.profiles import tanh_profile
from endoforce.params import Params

COARSE = GrowthOptions(order=2, h_face_nm=8.0, h_far_nm=30.0)


@pytest.fixture
def folder(tmp_path, monkeypatch):
    """A cache folder of this test only, and no discretisation in this process's memory."""
    monkeypatch.setenv(cache.ENV, str(tmp_path))
    monkeypatch.setattr(dz, "_DISCRETISATIONS", {})
    return tmp_path


def _assert_same(a: dz.Discretisation, b: dz.Discretisation) -> None:
    """Every array and number equal, bit for bit."""
    for f in dataclasses.fields(dz.Discretisation):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if hasattr(x, "toarray"):
            x, y = x.toarray(), y.toarray()
        np.testing.assert_array_equal(x, y, err_msg=f.name)


def test_built_once_then_read_back_bit_for_bit(folder):
    built, source = discretisation_for(Params(), COARSE)
    assert source == "built" and len(list(folder.glob(f"{dz.CACHE_NAME}-*.npz"))) == 1
    assert discretisation_for(Params(), COARSE)[1] == "memory"
    dz._DISCRETISATIONS.clear()
    read, source = discretisation_for(Params(), COARSE)
    assert source == "disk"
    _assert_same(built, read)


def test_a_growth_run_is_the_same_from_a_built_or_a_stored_discretisation(folder):
    """A result does not depend on where its discretisation came from."""
    runs = []
    for expected in ("built", "disk"):
        dz._DISCRETISATIONS.clear()
        model = GrowthModel(Params(), COARSE)
        assert model.discretisation_source == expected
        runs.append(model.solve(tanh_profile(), Stop(t=1.5)))
    np.testing.assert_array_equal(runs[0].f_sim_mpa, runs[1].f_sim_mpa)
    np.testing.assert_array_equal(runs[0].network.u_r_nm, runs[1].network.u_r_nm)
    assert runs[0].newton_iterations == runs[1].newton_iterations


def test_only_R_A_and_the_discretisation_options_make_the_key():
    base = dz.discretisation_key(Params(), COARSE)
    others = [Params().replace(mu_A=0.02), Params().replace(Z_p=20.0),
              Params().replace(P0=0.5)]
    assert all(dz.discretisation_key(p, COARSE) == base for p in others)
    solver = [dataclasses.replace(COARSE, **{name: value}) for name, value in
              (("linear", True), ("newton_rtol", 1e-9), ("assembly", "ngsolve"),
               ("threads", None), ("compile", "none"), ("dt_initial", 0.1))]
    assert all(dz.discretisation_key(Params(), o) == base for o in solver)
    changed = [dz.discretisation_key(Params().replace(R_A=90.0), COARSE)] + [
        dz.discretisation_key(Params(), dataclasses.replace(COARSE, **{name: value}))
        for name, value in (("h_face_nm", 4.0), ("order", 3), ("quadrature", 3),
                            ("face", "bonded"), ("face_samples_per_element", 4),
                            ("curve_order", 1), ("grading", 0.25))]
    assert len({base, *changed}) == 1 + len(changed)


def test_the_arrays_do_not_depend_on_the_parameters_left_out_of_the_key():
    """What justifies the key: other moduli, depth and pressure build the same arrays (the
    solver options are checked by the key test; no option but the listed ones reaches the
    arrays' builder)."""
    base = FEBody(Params(), COARSE).discretisation()
    other = FEBody(Params().replace(mu_A=0.02, K_A=0.5, Z_p=20.0, alpha=3.0),
                   dataclasses.replace(COARSE, linear=True)).discretisation()
    _assert_same(base, other)


@pytest.mark.parametrize("damage", ["truncate", "nan", "shape", "dimensions"])
def test_a_damaged_file_is_rebuilt(folder, damage):
    built, _ = discretisation_for(Params(), COARSE)
    path = next(folder.glob(f"{dz.CACHE_NAME}-*.npz"))
    if damage == "truncate":
        path.write_bytes(path.read_bytes()[:2000])
    else:
        with np.load(path) as data:
            arrays = {k: data[k] for k in data.files}
        if damage == "nan":
            arrays["B"][3, 2, 1] = np.nan
        elif damage == "shape":
            arrays["weight"] = arrays["weight"][:-1]
        else:
            arrays["dofs"] = arrays["dofs"].ravel()
        np.savez(path, **arrays)
    dz._DISCRETISATIONS.clear()
    again, source = discretisation_for(Params(), COARSE)
    assert source == "built"
    _assert_same(built, again)


def test_a_fresh_process_with_a_warm_cache_grows_without_ngsolve(folder):
    """The point of the cache: a growth run of a later process imports no NGSolve."""
    script = ("import sys; from endoforce.actin.forward import GrowthModel, Stop; "
              "from endoforce.actin.options import GrowthOptions; "
              "from endoforce.actin.profiles import tanh_profile; "
              "from endoforce.params import Params; "
              "m = GrowthModel(Params(), GrowthOptions(order=2, h_face_nm=8.0, h_far_nm=30.0)); "
              "r = m.solve(tanh_profile(), Stop(t=1.0)); "
              "print(m.discretisation_source, 'ngsolve' in sys.modules, r.converged)")
    env = {**os.environ, cache.ENV: str(folder)}
    runs = [subprocess.run([sys.executable, "-c", script], env=env, capture_output=True,
                           text=True, check=True).stdout.split() for _ in range(2)]
    assert runs == [["built", "True", "True"], ["disk", "False", "True"]]


def test_the_ngsolve_body_is_built_on_demand_at_the_models_state(folder):
    """fe_body() (the ParaView export's) holds the discretisation's dofs and the state."""
    model = GrowthModel(Params(), COARSE)
    result = model.solve(tanh_profile(), Stop(t=1.0))
    model.load_state(result)
    fe = model.fe_body()
    assert fe.matches(model.body.disc)
    np.testing.assert_array_equal(fe.u.vec.FV().NumPy(), result.state.u)
    other = FEBody(Params(), dataclasses.replace(COARSE, h_face_nm=4.0))
    assert not other.matches(model.body.disc)


def test_a_fresh_growth_stage_with_a_warm_cache_imports_no_ngsolve(folder):
    """``endoforce growth`` (its stage, with the forces for its stop target) of a later process:
    neither the wall nor the network needs NGSolve once both are on disk."""
    script = ("import sys; from endoforce.app.stages import growth; "
              "r = growth(figures=False); "
              "print(r.growth.converged, 'ngsolve' in sys.modules)")
    env = {**os.environ, cache.ENV: str(folder)}
    runs = [subprocess.run([sys.executable, "-c", script], env=env, capture_output=True,
                           text=True, check=True).stdout.split()[-2:] for _ in range(2)]
    assert runs == [["True", "True"], ["True", "False"]]

"""The condensed wall model on disk between processes (endoforce.cache, docs/wall.md)."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from endoforce import cache
from endoforce.forces.shape import GaussianShape
from endoforce.forces.wall import continuum
from endoforce.params import Params

#: A coarse contact face keeps these tests quick; the cache does not care about the mesh.
OPTIONS = {"h_contact_nm": 2.0}


@pytest.fixture
def folder(tmp_path, monkeypatch):
    """A cache folder of this test only, and no model in this process's memory."""
    monkeypatch.setenv(cache.ENV, str(tmp_path))
    monkeypatch.setattr(continuum, "_MODELS", {})
    return tmp_path


def _key(params=None, **options):
    return continuum.model_key(params or Params(), **{**OPTIONS, **options})


def _same_model(a, b, rtol=0.0):
    """Bit for bit (a file read back), or to ``rtol`` (two builds: NGSolve's sparse Cholesky
    does not repeat its last bits, 2e-13 here)."""
    def same(x, y):
        np.testing.assert_allclose(x, y, rtol=rtol, atol=0.0)

    for side in ("face", "bottom"):
        for f in continuum._FACE_FIELDS:
            same(getattr(getattr(a, side), f), getattr(getattr(b, side), f))
    same(a.compliance_nm_per_pn, b.compliance_nm_per_pn)
    same(a.load_map, b.load_map)
    same(a.full_contact_stiffness_pn_per_nm, b.full_contact_stiffness_pn_per_nm)
    assert a.n_dofs == b.n_dofs


def test_built_once_then_read_back_bit_for_bit(folder):
    key = _key()
    built, source = continuum.cached_model(key)
    assert source == "built"
    assert len(list(folder.glob("wall-model-*.npz"))) == 1
    assert continuum.cached_model(key)[1] == "memory"
    continuum._MODELS.clear()
    read, source = continuum.cached_model(key)
    assert source == "disk"
    _same_model(built, read)
    assert read.info["n_contact_nodes"] == built.info["n_contact_nodes"]


def _path(key):
    return cache.path_for(continuum.CACHE_NAME, key, continuum._stamp())


def test_a_different_parameter_mesh_option_or_code_is_a_different_entry(folder):
    paths = {_path(_key()), _path(_key(Params().replace(E_W=60.0))),
             _path(_key(h_contact_nm=1.5)),
             # a float that repr would round the same: exact keys keep them apart
             _path(_key(Params().replace(h_W=110.0 + 1e-13))),
             # the same key under other code (or other library versions)
             cache.path_for(continuum.CACHE_NAME, _key(), continuum._stamp() + " changed")}
    assert len(paths) == 5


def test_a_stored_model_answers_the_wall_exactly_as_the_built_one(folder):
    params = Params()
    shape = GaussianShape(params.A, params.beta)
    r = np.linspace(0.0, params.R_A, 401)
    fresh = continuum.solve_continuum_wall(shape, params, r, **OPTIONS)
    continuum._MODELS.clear()
    again = continuum.solve_continuum_wall(shape, params, r, **OPTIONS)
    assert (fresh.info["model_source"], again.info["model_source"]) == ("built", "disk")
    np.testing.assert_array_equal(fresh.f_W_mpa, again.f_W_mpa)
    assert fresh.delta_nm == again.delta_nm


@pytest.mark.parametrize("damage", ["truncate", "garbage", "wrong key", "nan"])
def test_a_damaged_file_is_rebuilt_and_rewritten(folder, damage):
    key = _key()
    built, _ = continuum.cached_model(key)
    path = _path(key)
    if damage == "truncate":
        path.write_bytes(path.read_bytes()[:1000])
    elif damage == "garbage":
        path.write_bytes(b"not an npz file")
    else:
        with np.load(path) as data:
            arrays = {k: data[k] for k in data.files}
        if damage == "wrong key":
            header = json.loads(str(arrays["header"]))
            header["key"] = "[]"
            arrays["header"] = np.array(json.dumps(header))
        else:
            arrays["compliance_nm_per_pn"][3, 3] = np.nan
        np.savez(path, **arrays)
    assert continuum.stored_model(key) is None
    continuum._MODELS.clear()
    model, source = continuum.cached_model(key)
    assert source == "built"
    _same_model(model, built, rtol=1e-10)
    assert continuum.stored_model(key) is not None  # rewritten


@pytest.mark.parametrize("value", ["off", "0", ""])
def test_the_cache_can_be_turned_off(tmp_path, monkeypatch, value):
    monkeypatch.setenv(cache.ENV, value)
    monkeypatch.setattr(continuum, "_MODELS", {})
    assert cache.cache_dir() is None
    model, source = continuum.cached_model(_key())
    arrays, header = model.to_arrays()
    assert source == "built" and cache.store("x", _key(), "stamp", arrays, header) is None
    assert continuum.stored_model(_key()) is None


def test_the_default_folder_follows_xdg(monkeypatch, tmp_path):
    monkeypatch.delenv(cache.ENV, raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert cache.cache_dir() == tmp_path / "endoforce"


def test_no_home_folder_means_no_cache(monkeypatch):
    monkeypatch.delenv(cache.ENV, raising=False)
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)

    def no_home():
        raise RuntimeError("Could not determine home directory.")

    monkeypatch.setattr(cache.Path, "home", staticmethod(no_home))
    assert cache.cache_dir() is None


def test_a_folder_that_cannot_be_written_is_passed_over(tmp_path, monkeypatch):
    blocker = tmp_path / "a file"
    blocker.write_text("")
    monkeypatch.setenv(cache.ENV, str(blocker / "cache"))  # under a file: mkdir fails
    monkeypatch.setattr(continuum, "_MODELS", {})
    model, source = continuum.cached_model(_key())
    assert source == "built" and model.compliance_nm_per_pn.size


def test_a_fresh_process_with_the_model_on_disk_does_not_load_ngsolve(folder):
    """The point of the cache: the forces stage of a later process needs no NGSolve."""
    script = ("import sys; from endoforce.app.stages import forces; "
              "r = forces(spring_comparison=False); "
              "print(r.balance.wall.info['model_source'], 'ngsolve' in sys.modules)")
    env = {**os.environ, cache.ENV: str(folder)}
    runs = [subprocess.run([sys.executable, "-c", script], env=env, capture_output=True,
                           text=True, check=True).stdout.split() for _ in range(2)]
    assert runs == [["built", "True"], ["disk", "False"]]

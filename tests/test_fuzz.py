"""Inputs that cannot crash the command line (docs/model.md §10, exit codes).

Random bytes, truncated shipped files, random CSV text and random study TOML go through the CLI
(typer's CliRunner). Each run either succeeds (a valid-by-chance input, exit 0) or exits 2 with
one line ``error: ...`` that names the file: never a traceback, never a library's internals.

Once an input has been read and checked, the physics is not what is fuzzed here: the forces
stage's ``compute_forces`` and the study runner after ``load_study`` are replaced by a stub that
ends the command with exit 0 ("the input was accepted"), which keeps every example fast. The
profile stage (halves, mean, Gaussian fit) still runs for real.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import typer
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from tests.conftest import EXAMPLE_PROFILES, SHARED_DATA
from typer.testing import CliRunner

import endoforce.app.stages
import endoforce.forces.stage
import endoforce.study.runner
from endoforce.app.cli import app

runner = CliRunner()
#: Examples per test: 50 in the suite (all seven tests ~10 s); ENDOFORCE_FUZZ_EXAMPLES=1000 for
#: a long hunt.
FUZZ = settings(max_examples=int(os.environ.get("ENDOFORCE_FUZZ_EXAMPLES", "50")),
                deadline=None, database=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
SHIPPED = sorted(SHARED_DATA.glob("*.txt")) + [EXAMPLE_PROFILES]
#: Text of a library's internals that must never reach the user.
INTERNALS = ("Traceback", "pydantic", "errors.pydantic.dev", "File \"", "struct.error")


def _accepted(*args: Any, **kwargs: Any) -> None:
    raise typer.Exit(0)


@pytest.fixture
def stub_physics(monkeypatch):
    monkeypatch.setattr(endoforce.forces.stage, "compute_forces", _accepted)
    real_load = endoforce.study.runner.load_study

    def load_then_stop(study: Any) -> None:
        real_load(study)
        raise typer.Exit(0)

    monkeypatch.setattr(endoforce.study.runner, "load_study", load_then_stop)


def assert_clean(res: Any, path: Path) -> None:
    """Exit 0, or exit 2 with one ``error:`` line naming ``path`` and no internals."""
    out = res.output
    assert res.exception is None or isinstance(res.exception, SystemExit), out
    if res.exit_code == 0:
        return
    assert res.exit_code == 2, out
    errors = [ln for ln in out.splitlines() if ln.startswith("error:")]
    assert len(errors) == 1, out
    assert str(path) in errors[0], out
    for text in INTERNALS:
        assert text not in out, out


def forces_on(tmp_path: Path, content: bytes, suffix: str) -> None:
    path = tmp_path / f"fuzz{suffix}"
    path.write_bytes(content)
    args = ["forces", "--wall", "spring", "--profiles", str(path), "--out", str(tmp_path / "o")]
    if suffix == ".txt":
        args += ["--voxel-nm", "1.0"]
    assert_clean(runner.invoke(app, args), path)


@FUZZ
@given(content=st.binary(max_size=600), suffix=st.sampled_from([".mod", ".csv", ".txt"]))
def test_random_bytes_as_a_profile_file(tmp_path, stub_physics, content, suffix):
    forces_on(tmp_path, content, suffix)


@FUZZ
@given(data=st.data())
def test_truncated_shipped_profile_files(tmp_path, stub_physics, data):
    source = data.draw(st.sampled_from(SHIPPED))
    raw = source.read_bytes()
    cut = data.draw(st.integers(0, len(raw)))
    forces_on(tmp_path, raw[:cut], source.suffix)


@pytest.fixture(scope="module")
def valid_mod(tmp_path_factory) -> bytes:
    """A real binary IMOD model: Tomo14's model2point export written by imodmodel."""
    import imodmodel
    import pandas as pd

    pts = np.loadtxt(SHARED_DATA / "Membrane_2018June_Tomo14_Early_Invagination.txt")
    df = pd.DataFrame({"object_id": pts[:, 0].astype(int), "contour_id": pts[:, 1].astype(int),
                       "x": pts[:, 2], "y": pts[:, 3], "z": pts[:, 4]})
    path = tmp_path_factory.mktemp("mod") / "tomo14.mod"
    imodmodel.write(df, path)
    return path.read_bytes()


# each parses a whole model and, where its slices stay parallel, fits the site's axis in space
# (~3-5 s, forces.meridian.slice_axis): a fifth of the examples keeps the suite's time
@settings(FUZZ, max_examples=max(FUZZ.max_examples // 5, 1))
@given(data=st.data())
def test_truncated_and_corrupted_imod_models(tmp_path, stub_physics, valid_mod, data):
    raw = bytearray(valid_mod)
    if data.draw(st.booleans(), label="truncate"):
        raw = raw[:data.draw(st.integers(0, len(raw)))]
    else:  # overwrite a few bytes anywhere (headers, counts, chunk names, points)
        for _ in range(data.draw(st.integers(1, 4))):
            raw[data.draw(st.integers(0, len(raw) - 1))] = data.draw(st.integers(0, 255))
    forces_on(tmp_path, bytes(raw), ".mod")


_CSV_ALPHABET = list("0123456789.,-+eE \t\n\r#\"'") + ["x_nm", "z_nm", "profile_id", "nan",
                                                        "inf", "\x00", "é"]


@FUZZ
@given(text=st.lists(st.sampled_from(_CSV_ALPHABET), max_size=120).map("".join))
def test_random_csv_text(tmp_path, stub_physics, text):
    forces_on(tmp_path, text.encode(), ".csv")


@FUZZ
@given(rows=st.lists(st.tuples(st.floats(), st.floats(), st.sampled_from(["a", "b", ""])),
                     max_size=60))
def test_random_csv_numbers(tmp_path, stub_physics, rows):
    text = "x_nm,z_nm,profile_id\n" + "".join(f"{x},{z},{p}\n" for x, z, p in rows)
    forces_on(tmp_path, text.encode(), ".csv")


# ------------------------------------------------------------------------- study files

def _toml(value: Any) -> str:
    """A TOML value (inline tables and arrays), enough for random documents."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf") \
            if math.isinf(value) else repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):  # a TOML basic string: JSON's escapes, DEL escaped too
        return json.dumps(value, ensure_ascii=False).replace("\x7f", "\\u007f")
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return "{" + ", ".join(f"{_toml(k)} = {_toml(v)}" for k, v in value.items()) + "}"


def toml_document(doc: dict[str, Any]) -> str:
    return "".join(f"{_toml(k)} = {_toml(v)}\n" for k, v in doc.items())


_TEXT = st.text(st.characters(blacklist_categories=("Cs",)), max_size=6)


_KEYS = st.sampled_from(
    ["study", "base", "vary", "forces", "growth", "invert", "bootstrap", "cluster", "name", "run",
     "wall", "selection", "profiles", "voxel_nm", "outputs", "mode", "description", "P0", "E_W",
     "alpha", "mu_A", "cgp_variant", "start", "stop", "num", "scale", "samples", "seed",
     "resample", "bands", "sample", "low", "high", "h_face_nm", "method"]) | _TEXT
_SCALARS = (st.booleans() | st.integers(-3, 300) | st.floats() | _TEXT
            | st.sampled_from(["forces", "growth", "invert", "spring", "continuum", "grid", "zip",
                               "bootstrap", "halves", "none", "log", "linear", "285kBT",
                               "0.5MPa", "all", "outlier_rejection", "F_A_pN", "R_W_nm", "t"]))
_VALUES = st.recursive(_SCALARS, lambda inner: st.lists(inner, max_size=4)
                       | st.dictionaries(_KEYS, inner, max_size=4), max_leaves=12)
_STUDY = st.fixed_dictionaries(
    {"study": st.fixed_dictionaries({"name": st.just("fuzz")},
                                    optional={k: _VALUES for k in ("run", "wall", "outputs",
                                                                   "mode", "selection")})},
    optional={"vary": st.dictionaries(_KEYS, _VALUES, max_size=3),
              "base": st.dictionaries(_KEYS, _VALUES, max_size=3),
              "bootstrap": _VALUES, "growth": _VALUES, "cluster": _VALUES})


_NUMBER = st.floats(-10, 10) | st.integers(-3, 5) | st.sampled_from(["0.5MPa", "285kBT", "x", ""])
_PARAM = st.sampled_from(["P0", "E_W", "nu_W", "alpha", "mu_A", "s0", "kappa_CGP", "R_A"])
#: Near-valid studies: the layout is right, names and numbers are random, so that the checks
#: deep in the parser (ranges, values against the parameters' limits, bootstrap) are reached.
_NEAR_VALID = st.fixed_dictionaries(
    {"study": st.fixed_dictionaries(
        {"name": st.just("fuzz"),
         "wall": st.sampled_from(["spring", "continuum", "spring", "wal"])},
        optional={"mode": st.sampled_from(["grid", "zip", "bootstrap"]),
                  "outputs": st.lists(st.sampled_from(["F_A_pN", "R_W_nm", "peak_pull_mpa",
                                                       "E_A"]), min_size=1, max_size=2)})},
    optional={
        "vary": st.dictionaries(_PARAM, st.lists(_NUMBER, max_size=3) | st.fixed_dictionaries(
            {"start": _NUMBER, "stop": _NUMBER,
             "num": st.integers(-1, 4) | st.just(10**9) | _NUMBER},
            optional={"scale": st.sampled_from(["linear", "log", "cubic"])}), max_size=2),
        "base": st.dictionaries(_PARAM, _NUMBER, max_size=2),
        "bootstrap": st.fixed_dictionaries(
            {"samples": st.integers(-1, 5) | st.just(10**12) | _NUMBER},
            optional={"resample": st.sampled_from(["halves", "none"]),
                      "bands": st.lists(_NUMBER, max_size=3),
                      "sample": st.dictionaries(_PARAM, st.lists(_NUMBER, max_size=3),
                                                max_size=2)})})


def study_on(tmp_path: Path, content: bytes) -> None:
    path = tmp_path / "fuzz.toml"
    path.write_bytes(content)
    res = runner.invoke(app, ["study", str(path), "--out", str(tmp_path / "o"),
                              "--scheduler", "synchronous"])
    assert_clean(res, path)


@FUZZ
@given(doc=st.dictionaries(_KEYS, _VALUES, max_size=5) | _STUDY | _NEAR_VALID)
def test_random_study_toml(tmp_path, stub_physics, doc):
    study_on(tmp_path, toml_document(doc).encode("utf-8", "surrogatepass"))


@FUZZ
@given(content=st.binary(max_size=300) | st.text(max_size=200).map(
    lambda s: s.encode("utf-8", "surrogatepass")))
def test_random_bytes_as_a_study_file(tmp_path, stub_physics, content):
    study_on(tmp_path, content)


# ------------------------------------------------- the failures the fuzzing found, pinned

def _tomo_rows(n: int) -> str:
    return "".join(f"1 1 {i} 0 {i * i % 7}\n" for i in range(n))


@pytest.mark.parametrize("suffix, content, message", [
    (".csv", b"\x83v|\x85", "not a UTF-8 text file"),  # was: the codec's message, no file
    (".txt", b"\x81", "not a UTF-8 text file"),
    (".csv", b"x_nm,z_nm\n1,\x002\n", "NUL bytes"),
    (".txt", _tomo_rows(5).encode(), "no contour with at least 8 points"),  # named the stem
    (".txt", ("nan 1 1 2 3\n" + _tomo_rows(9)).encode(), "object/contour ids"),
    (".csv", b"x_nm,z_nm\n1e300,2\n", "beyond"),
    (".csv", ("x_nm,z_nm\n" + "".join(f"{x / 10},{-(x * x) / 100 - 1}\n"
                                      for x in range(-20, 21))).encode(), "too short"),
    (".mod", b"PNzW\xc6S\xee\xc0O\x15\x84", "does not start with 'IMOD'"),  # was: pydantic text
])
def test_reader_failures_found_by_fuzzing(tmp_path, suffix, content, message):
    path = tmp_path / f"bad{suffix}"
    path.write_bytes(content)
    args = ["forces", "--wall", "spring", "--profiles", str(path), "--out", str(tmp_path / "o")]
    res = runner.invoke(app, [*args, "--voxel-nm", "1"] if suffix == ".txt" else args)
    assert_clean(res, path)
    assert res.exit_code == 2 and message in res.output, res.output


def test_a_truncated_imod_model_is_an_error_not_an_endless_loop(tmp_path, valid_mod):
    # imodmodel reads the empty name at the end of a truncated model as an unknown chunk of
    # size 0, forever; the layout walk stops it first
    path = tmp_path / "cut.mod"
    path.write_bytes(valid_mod[:-4])  # without its IEOF marker
    res = runner.invoke(app, ["forces", "--wall", "spring", "--profiles", str(path),
                              "--out", str(tmp_path / "o")])
    assert_clean(res, path)
    assert res.exit_code == 2 and "truncated" in res.output


@pytest.mark.parametrize("content, message", [
    (b"\x80", "not a UTF-8 text file"),  # was: the codec's message, no file
    (b'[study]\nname = "t"\nwall = "spring"\n[vary]\nP0 = {start = 0.1, stop = 1, '
     b'num = 1000000000}\n', "at most 1,000,000"),  # was: a 8 GB linspace
])
def test_study_file_failures_found_by_fuzzing(tmp_path, content, message):
    path = tmp_path / "bad.toml"
    path.write_bytes(content)
    res = runner.invoke(app, ["study", str(path), "--out", str(tmp_path / "o"),
                              "--scheduler", "synchronous"])
    assert_clean(res, path)
    assert res.exit_code == 2 and message in res.output, res.output

import math

import pytest

from endoforce.params import KBT_PN_NM, ParameterError, Params, names, parse_value


def test_baseline_matches_spec_section_1():
    p = Params()
    assert p.E_W == 110 and p.nu_W == 0.49 and p.P0 == 0.5 and p.mu_A == 0.08
    assert math.isclose(p.kappa_CGP, 1171.35) and math.isclose(p.kappa_B, 82.2)
    assert p.K_M_eff == 20.0 and math.isclose(p.K_A_eff, 0.8)
    assert p.A == 8.8


def test_derived_moduli_follow_their_base_unless_set():
    assert Params(mu_A=0.02).K_A_eff == pytest.approx(0.2)
    assert Params(mu_A=0.02, K_A=1.0).K_A_eff == 1.0
    assert Params().replace(mu_M=5).K_M_eff == 10


@pytest.mark.parametrize("change, word", [
    ({"E_W": -1.0}, "E_W"), ({"nu_W": 0.5}, "nu_W"), ({"nu_W": -0.1}, "nu_W"),
    ({"h_W": 0.0}, "h_W"), ({"P0": float("nan")}, "P0"), ({"mu_A": "x"}, "mu_A"),
    ({"cgp_variant": "cubic"}, "cgp_variant"),
])
def test_non_physical_values_name_the_parameter(change, word):
    with pytest.raises(ParameterError, match=word):
        Params(**change)


def test_set_overrides_with_units():
    p = Params().with_overrides(["kappa_CGP=285kBT", "sigma=1e-4N/m", "E_W=55", "mu_A=80kPa"])
    assert p.kappa_CGP == pytest.approx(285 * KBT_PN_NM)
    assert p.sigma == pytest.approx(0.1)
    assert p.E_W == 55 and p.mu_A == pytest.approx(0.08)


def test_unknown_name_and_bad_unit_are_clear():
    with pytest.raises(ParameterError, match="unknown parameter 'P00'.*did you mean 'P0'"):
        Params().with_overrides(["P00=1"])
    with pytest.raises(ParameterError, match="unit 'kBT' not understood"):
        parse_value("P0", "1kBT")
    with pytest.raises(ParameterError, match="NAME=VALUE"):
        Params().with_overrides(["P0"])


def test_json_round_trip_keeps_derived_moduli_derived():
    p = Params(P0=1.0, mu_A=0.02)
    q = Params.from_json(p.to_json())
    assert q == p and q.K_A is None
    assert set(p.to_dict()) == set(names())


def test_toml_overrides(tmp_path):
    f = tmp_path / "p.toml"
    f.write_text('[params]\nP0 = 1.0\nkappa_CGP = "100kBT"\n')
    p = Params.from_toml(f)
    assert p.P0 == 1.0 and p.kappa_CGP == pytest.approx(411.0)

"""Order-of-magnitude estimates against the paper's numbers (docs/model.md §9)."""

import pytest

from endoforce.forces import estimates as est


def test_stokes_drag_is_0p3e_minus3_pN():
    assert est.stokes_drag_pN() == pytest.approx(0.335e-3, rel=0.01)


def test_ratchet_stall_force_about_5_pN():
    assert est.ratchet_stall_force_pN() == pytest.approx(4.56, rel=0.01)


def test_euler_buckling_38_pN():
    assert est.euler_buckling_pN() == pytest.approx(38.3, rel=0.01)


def test_force_per_filament_and_validation():
    assert est.force_per_filament_pN(2800, 140) == pytest.approx(20.0)
    with pytest.raises(ValueError, match="positive"):
        est.force_per_filament_pN(2800, 0)


def test_packing_fraction_and_concentration_scale_with_filaments():
    c100 = est.actin_concentration_uM(100, 63)
    assert est.actin_concentration_uM(200, 63) == pytest.approx(2 * c100)
    # 100 filaments of 63 nm: 2333 subunits in 2.09e-18 L -> 1.85 mM.
    assert c100 == pytest.approx(1850, rel=0.01)
    assert 0 < est.packing_fraction(100, 63) < 1


def test_paper_actin_copies_give_millimolar_and_a_dense_network():
    # 5000 subunits in a 100 nm hemisphere (2.09e-18 L): 5000 / N_A / V = 3.96 mM (hand
    # arithmetic, to 0.5 %); the filaments fill about a quarter of the volume (7 nm, 2.7 nm/sub)
    from endoforce.forces.estimates import copies_concentration_mM, copies_packing_fraction

    assert copies_concentration_mM(5000) == pytest.approx(3.964, rel=5e-3)
    assert copies_concentration_mM(10000) == pytest.approx(2 * copies_concentration_mM(5000))
    assert copies_packing_fraction(5000) == pytest.approx(0.248, rel=5e-3)
    with pytest.raises(ValueError, match="positive"):
        copies_concentration_mM(0)

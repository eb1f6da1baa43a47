"""Order-of-magnitude physics of the paper's discussion (docs/model.md §9).

Each estimate is a pure function with its inputs as arguments, defaults the paper's values.
"""

from __future__ import annotations

import math

from endoforce.params import KBT_PN_NM

#: Avogadro's number, 1/mol.
AVOGADRO = 6.02214076e23
#: Rise per actin subunit along a filament, nm (2.7 nm: 370 subunits per um).
SUBUNIT_RISE_NM = 2.7
#: Actin filament diameter, nm.
FILAMENT_DIAMETER_NM = 7.0


def stokes_drag_pN(eta_pa_s: float = 8.9e-3, radius_nm: float = 100.0,
                   speed_nm_s: float = 20.0) -> float:
    """Stokes drag 6 pi eta R v on a sphere, pN (the paper: 0.3e-3 pN for the invagination)."""
    newton = 6 * math.pi * eta_pa_s * radius_nm * 1e-9 * speed_nm_s * 1e-9
    return newton * 1e12


def ratchet_stall_force_pN(delta_nm: float = SUBUNIT_RISE_NM, actin_uM: float = 2.0,
                           critical_uM: float = 0.1, kBT_pN_nm: float = KBT_PN_NM) -> float:
    """Brownian-ratchet stall force (kBT/delta) ln(A/A_c) of one filament, pN (~5 pN)."""
    if actin_uM <= 0 or critical_uM <= 0:
        raise ValueError("actin and critical concentrations must be positive (uM)")
    return kBT_pN_nm / delta_nm * math.log(actin_uM / critical_uM)


def force_per_filament_pN(F_A_pN: float, n_filaments: int) -> float:
    """Total pulling force F_A / N shared by N growing filaments, pN (docs/model.md §9)."""
    if n_filaments <= 0:
        raise ValueError("n_filaments must be positive")
    return F_A_pN / n_filaments


def euler_buckling_pN(persistence_nm: float = 15_000.0, length_nm: float = 63.0,
                      kBT_pN_nm: float = KBT_PN_NM) -> float:
    """Euler buckling force pi^2 kBT l_p / (2 l)^2 of a filament clamped at one end, pN (38 pN)."""
    return math.pi**2 * kBT_pN_nm * persistence_nm / (2 * length_nm) ** 2


def hemisphere_volume_nm3(radius_nm: float) -> float:
    """Volume of the actin network's hemisphere, nm^3."""
    return 2.0 / 3.0 * math.pi * radius_nm**3


def actin_concentration_uM(n_filaments: int, filament_length_nm: float,
                           radius_nm: float = 100.0) -> float:
    """Filamentous actin concentration in the hemispherical network, uM."""
    subunits = n_filaments * filament_length_nm / SUBUNIT_RISE_NM
    litres = hemisphere_volume_nm3(radius_nm) * 1e-24
    return subunits / AVOGADRO / litres * 1e6


def packing_fraction(n_filaments: int, filament_length_nm: float, radius_nm: float = 100.0,
                     diameter_nm: float = FILAMENT_DIAMETER_NM) -> float:
    """Volume fraction of the hemisphere occupied by filaments (cylinders of diameter d)."""
    filament_volume = n_filaments * math.pi * (diameter_nm / 2) ** 2 * filament_length_nm
    return filament_volume / hemisphere_volume_nm3(radius_nm)


#: Polymerized actin at an endocytic site, subunits (the paper's abstract: 5000-10000 copies).
ACTIN_COPIES = (5000, 10000)


def copies_concentration_mM(copies: int, radius_nm: float = 100.0) -> float:
    """Concentration of ``copies`` actin subunits in the hemisphere of radius R_A, mM."""
    if copies <= 0 or radius_nm <= 0:
        raise ValueError("copies and radius_nm must be positive")
    litres = hemisphere_volume_nm3(radius_nm) * 1e-24
    return copies / AVOGADRO / litres * 1e3


def copies_packing_fraction(copies: int, radius_nm: float = 100.0,
                            diameter_nm: float = FILAMENT_DIAMETER_NM) -> float:
    """Volume fraction of the hemisphere filled by ``copies`` subunits as filaments of
    diameter d (SUBUNIT_RISE_NM of filament per subunit)."""
    if copies <= 0 or radius_nm <= 0:
        raise ValueError("copies and radius_nm must be positive")
    length = copies * SUBUNIT_RISE_NM
    return math.pi * (diameter_nm / 2) ** 2 * length / hemisphere_volume_nm3(radius_nm)


def all_estimates(F_A_pN: float, n_filaments: tuple[int, int] = (100, 150),
                  filament_length_nm: float = 63.0, radius_nm: float = 100.0) -> dict:
    """Every estimate, for summary.json and the report."""
    lo, hi = n_filaments
    return {
        "stokes_drag_pN": stokes_drag_pN(radius_nm=radius_nm),
        "ratchet_stall_force_pN": ratchet_stall_force_pN(),
        "euler_buckling_pN": euler_buckling_pN(length_nm=filament_length_nm),
        "force_per_filament_pN": {str(lo): force_per_filament_pN(F_A_pN, lo),
                                  str(hi): force_per_filament_pN(F_A_pN, hi)},
        "actin_concentration_uM": {str(n): actin_concentration_uM(n, filament_length_nm,
                                                                  radius_nm)
                                   for n in (lo, hi)},
        "packing_fraction": {str(n): packing_fraction(n, filament_length_nm, radius_nm)
                             for n in (lo, hi)},
        # with the paper's own input, the 5000-10000 actin copies of the site
        "actin_copies_concentration_mM": {str(c): copies_concentration_mM(c, radius_nm)
                                          for c in ACTIN_COPIES},
        "actin_copies_packing_fraction": {str(c): copies_packing_fraction(c, radius_nm)
                                          for c in ACTIN_COPIES},
    }

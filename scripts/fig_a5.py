"""Draw the paper's Fig. A5 (the start-profile family grown and compared with f_A) as a PNG.

Each start profile (tanh with eta = 0.16 1/nm and r0 = 42.0, 52.5, 63.0 nm; the arctangent
profile of eq. A4, r0 = 39.5 nm, width 14.5 nm) is grown with the nonlinear network until its
peak pull equals the required one (docs/model.md §7, §8), at the baseline (docs/model.md §1,
continuum wall). The numbers of the same runs are the ``fig_a5`` table of docs/studies.md
(``scripts/appendix_numbers.py``).

Usage::

    .venv/bin/python scripts/fig_a5.py [--out docs/figures/fig_a5.png]
"""

from __future__ import annotations

import argparse
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    from endoforce.app.actin_figures import start_profiles_figure
    from endoforce.app.plots import save

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=REPO / "docs" / "figures" / "fig_a5.png")
    args = ap.parse_args(argv)
    from endoforce.app.appendix import start_profile_family

    b, runs = start_profile_family()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    print(save(start_profiles_figure(b.r_nm, b.f_A_mpa, runs), args.out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

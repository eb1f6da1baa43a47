"""``python -m endoforce.app.calibrate``: the one calibration of docs/model.md §9 from the
command line (:func:`endoforce.forces.calibrate.calibrate_beta`, printed as JSON); ``--write``
also puts the value into ``src/endoforce/params.py`` (the BETA_DEFAULT and BETA_CALIBRATED
lines only). ``--spring`` calibrates the spring bed's factor instead. See docs/calibration.md.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path
from typing import Any

import endoforce.params
from endoforce.forces.calibrate import (
    F_A_PAPER_PN,
    R_W_PAPER_NM,
    calibrate_beta,
    calibrate_spring,
)


def write_beta_default(beta: float, params_py: str | Path | None = None) -> Path:
    """Rewrite the BETA_DEFAULT and BETA_CALIBRATED lines of params.py (nothing else)."""
    path = Path(params_py) if params_py else Path(endoforce.params.__file__)
    text = path.read_text()
    new, n1 = re.subn(r"^BETA_DEFAULT = .*$", f"BETA_DEFAULT = {beta:.6e}", text, flags=re.M)
    new, n2 = re.subn(r"^BETA_CALIBRATED = .*$", "BETA_CALIBRATED = True", new, flags=re.M)
    if n1 != 1 or n2 != 1:
        raise RuntimeError(f"{path}: expected one BETA_DEFAULT and one BETA_CALIBRATED line")
    path.write_text(new)
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m endoforce.app.calibrate",
        description="Calibrate BETA_DEFAULT: the beta giving R_W = 48 nm at baseline "
                    "(continuum wall, docs/model.md §9).")
    parser.add_argument("--target", type=float, default=R_W_PAPER_NM, help="R_W target, nm")
    parser.add_argument("--h-contact", type=float, default=None,
                        help="contact-face element size, nm (default: the wall's default)")
    parser.add_argument("--order", type=int, default=None, help="element order (default 2)")
    parser.add_argument("--spring", action="store_true",
                        help="calibrate the spring-bed factor on E_W/h_W instead (bare spring "
                             "bed, R_W = --target; docs/calibration.md)")
    parser.add_argument("--write", action="store_true",
                        help="write the value into src/endoforce/params.py")
    args = parser.parse_args(argv)
    if args.spring:
        spring = calibrate_spring(target_R_W_nm=args.target).summary()
        spring["F_A_vs_paper"] = spring["F_A_pN"] / F_A_PAPER_PN - 1.0
        print(json.dumps(spring, indent=2))
        return 0
    opts: dict[str, Any] = {}
    if args.h_contact is not None:
        opts["h_contact_nm"] = args.h_contact
    if args.order is not None:
        opts["order"] = args.order
    cal = calibrate_beta(target_R_W_nm=args.target, wall_options=opts)
    out = cal.summary()
    out["F_A_vs_paper"] = cal.F_A_pN / F_A_PAPER_PN - 1.0
    print(json.dumps(out, indent=2))
    if args.write:
        path = write_beta_default(cal.beta_per_nm2)
        print(f"wrote BETA_DEFAULT = {cal.beta_per_nm2:.6e} to {path}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Write ``demo_previous_generation.tir``: the demo's base tire (``make demo``).

A made-up "previous generation" of the MF 6.2 sample tire of ``../shared/tires``: the same
file with seven lateral and aligning coefficients changed, so that it differs from the MF 6.1
sample (the demo's target, whose force coefficients equal the MF 6.2 sample's) in cornering
stiffness, its load dependence, friction and its load dependence, the curve's shape and
curvature, and the pneumatic trail. Several of these changes reach no CV the demo varies
(``PEY1``, ``PCY1``, ``PDY2`` only through the load ratio), so the demo is not an exact
inverse of the change. Licence: that of the MF 6.2 sample (``../shared/tires/
LICENSE-MFeval.txt``, BSD-3-Clause, MFeval 4.0 by Marco Furlan Tassara).

Run from the repository root: ``.venv/bin/python examples/tires/make_demo_base.py``.
"""

from __future__ import annotations

from pathlib import Path

from sim.tire.tir_io import format_tir, read_tir

HERE = Path(__file__).resolve().parent
SOURCE = HERE.parents[2] / "shared" / "tires" / "MagicFormula62_Paramerters.tir"
TARGET = HERE / "demo_previous_generation.tir"

#: The changed coefficients: name -> (value, what it changes). The sample's values are
#: PKY1 27.42, PKY2 3.661, PDY1 1.018, PDY2 -0.1377, PEY1 -0.1998, PCY1 1.514, QDZ1 0.0843.
CHANGES: dict[str, tuple[float, str]] = {
    "PKY1": (23.3, "cornering stiffness K_ya/F_z0 at its maximum: -15 %"),
    "PKY2": (3.2, "load of that maximum: lower"),
    "PDY1": (0.95, "lateral friction mu_y at F_z0: -7 %"),
    "PDY2": (-0.18, "friction's fall with load: steeper"),
    "PEY1": (-0.45, "curvature E_y: a rounder peak"),
    "PCY1": (1.45, "shape factor C_y"),
    "QDZ1": (0.095, "peak pneumatic trail: +13 %"),
}


def main() -> None:
    tire = read_tir(SOURCE)
    text = format_tir(tire, {k: v for k, (v, _why) in CHANGES.items()})
    header = [
        "$ tireopt demo base tire: the MF 6.2 sample of MFeval 4.0",
        "$ (MagicFormula62_Paramerters.tir, BSD-3-Clause, Marco Furlan Tassara)",
        "$ with these coefficients changed by examples/tires/make_demo_base.py:",
        *(f"$   {k} = {v:g}  ({why})" for k, (v, why) in CHANGES.items()),
    ]
    TARGET.write_text("\r\n".join(header) + "\r\n" + text, encoding="utf-8", newline="")
    print(f"wrote {TARGET}")


if __name__ == "__main__":
    main()

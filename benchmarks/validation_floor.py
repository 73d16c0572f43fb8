"""Where the validation's error floor comes from (a diagnosis script, not a test).

The validation (ADR 0009) optimises CVs on a *generic* base tire. If even the real tire's own
CVs, translated onto that base, miss the real tire's OMC, no optimizer can reach ``Err < 1 %``:
the gap is the CV catalogue's. This script measures that floor and how much of it each group
of MF parameters explains:

1. ``real``: the real tire itself (Err 0 by construction: the check of the bookkeeping);
2. ``clone``: every CV of the real tire that its version defines (``mf_to_cv``), translated
   onto the generic base (``cv_to_mf``);
3. ``clone + GROUP``: the clone with the real tire's own values of the MF parameters whose
   names start with the group's prefixes copied in (what the CVs fail to carry).

Err and the per-maneuver errors use the validation's criteria and weights
(:func:`analysis.validation.case.reference_criteria`, 1/n_g per maneuver) and ranges
measured over a 64-point Sobol' design of the eight :data:`REDUCED_CVS` on the generic base (the
normalisation of a population search's first generation).

Results (MF 6.1 sample, default car, 2026-12-13; Err and per maneuver in %; ``+`` rows are
the clone with those groups copied). First diagnosis, with the catalogue of 56 CVs whose only
κ-induced side-force CV was a value at α = 3°::

    clone (56 CVs)                  Err  20.20  ramp 3.95 sine 2.59 step 3.95 freq 2.50 brake 7.21
    clone + RVY                     Err   4.91  ramp 1.22 sine 1.03 step 0.56 freq 0.53 brake 1.57

The κ-induced side force S_Vyκ (RVY1-6) was three quarters of the floor: the sample's RVY3 =
121 (camber term) with RVY5 = -0.006 and RVY6 = -380 makes a camber-dependent side force that
saturates at |κ| ≈ 0.5 %, the drive slip of constant-speed cornering.

With the five S_Vyκ CVs of :mod:`sim.tire.cv_kappa_induced` (value at α = 0, camber secant,
load change, slip shape, slip-angle decay; 60 CVs)::

                                      Err   ramp  sine  step  freq brake
    real                              0.00   (the bookkeeping's check)
    clone (60 CVs)                    5.31   0.81  1.39  1.35  0.53  1.23
    clone (61 CVs, + fx_peak_asym_load) 5.62 0.81  1.40  1.37  0.54  1.50
    clone, before the S_Vyk CVs (56) 16.75   3.70  2.50  3.64  2.50  4.42
    clone + RVY                       4.71   1.22  1.03  0.56  0.53  1.37
    + RVY + aligning (Q*Z, SSZ)       4.23   0.79  1.38  1.21  0.16  0.70
    + RVY + combined lateral (R*Y)    7.38   1.74  0.85  0.64  0.76  3.38
    + RVY + lateral pure (P*Y)        4.37   1.10  0.48  0.94  0.61  1.24
    + RVY + longitudinal (P*X)        4.74   0.86  1.17  0.92  0.35  1.43
    clone on a base with RVY5 = 1     4.69
    ... RVY5 = 0.5                    4.69
    ... RVY5 = -0.006 (the real's)    4.70

(Ranges from the Sobol' design of :data:`REDUCED_CVS` in their default bounds; since
``fy_kappa_induced`` is read at α = 0 its bounds are ±300 N instead of ±200 N, which widens
some ranges against the first table's.)

The clone now reaches about what copying RVY1-6 reaches (5.3 against 4.7 %). A first version with
the force CVs at α = 3° made it worse (31 %, braking 19 %): the odd part of F_y at 3° holds
G_yκ's asymmetry (RHY1) besides S_Vyκ; the generic base has none, so its S_Vyκ carried it,
amplified by the slip-angle decay, into straight braking. RVY5, the slip shape beyond the two
slips the CVs fix, stays the base's: it moves the floor by 0.6 % at most. What is left (about
5 %) is spread over the groups: no other single group explains more than about 1 %.

MF 5.2 sample (``--tire ../shared/tires/MagicFormula52_Paramerters.tir``, 2026-12-14)::

                                      Err   ramp  sine  step  freq brake
    clone (52 CVs, before fx_peak_asym_load) 15.13   3.26  0.52  2.64  0.45  8.27
    clone + P*X                        6.61   2.34  0.42  1.57  0.27  2.02
    clone (53 CVs)                     7.02   2.39  0.41  1.59  0.16  2.48
    clone + RHX1 (G_xα's shift)        5.05   1.25  0.39  0.49  0.74  2.17

The sample's PVX2 (the load change of the F_x peak asymmetry) was the braking part; the CV
``fx_peak_asym_load`` carries it now (ADR 0009, addendum 3).

Run: ``.venv/bin/python benchmarks/validation_floor.py [--tire FILE.tir] [--n 64]``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

DEFAULT_TIRE = REPO.parent / "shared" / "tires" / "MagicFormula61_Paramerters.tir"
#: MF parameter groups copied from the real tire into the clone (name prefixes).
GROUPS: dict[str, tuple[str, ...]] = {
    "RVY": ("RVY",),
    "RVY + aligning (Q*Z, SSZ)": ("RVY", "QBZ", "QCZ", "QDZ", "QEZ", "QHZ", "SSZ"),
    "RVY + combined lateral (R*Y)": ("RVY", "RBY", "RCY", "REY", "RHY"),
    "RVY + lateral pure (P*Y)": ("RVY", "PCY", "PDY", "PEY", "PHY", "PKY", "PVY"),
    "RVY + longitudinal (P*X)": ("RVY", "PCX", "PDX", "PEX", "PHX", "PKX", "PVX"),
}
#: The κ-induced side-force CVs added after this script's first diagnosis (ADR 0009).
SVYK_NEW = ("fy_kappa_induced_camber", "fy_kappa_induced_load", "kappa_induced_slip_ratio",
            "kappa_induced_alpha_ratio")  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tire", type=Path, default=DEFAULT_TIRE)
    ap.add_argument("--n", type=int, default=64, help="Sobol' designs for the ranges.")
    args = ap.parse_args(argv)

    from analysis.studies import sample
    from analysis.validation.case import (
        REDUCED_CVS,
        VALIDATION_MANEUVERS,
        clone_on_base,
        neutral_base_text,
        reference_criteria,
    )
    from ga.base import Objective
    from sim.evaluation import evaluate
    from sim.omc import get_omc
    from sim.tire.cv_catalogue import default_bounds
    from sim.tire.parameters import MFParameterBatch
    from sim.tire.tir_io import parse_tir, read_tir
    from sim.vehicle.parameters import DEFAULT_VEHICLE

    maneuvers = list(VALIDATION_MANEUVERS)
    real_file = read_tir(args.tire)
    real = real_file.to_batch()
    base = parse_tir(neutral_base_text(real_file)).to_batch()
    crit = reference_criteria(real, DEFAULT_VEHICLE, VALIDATION_MANEUVERS)
    names = list(crit.names)
    lb, ub = default_bounds(list(REDUCED_CVS))
    X = sample("metamodel", lb, ub, args.n, 0)
    Y = evaluate(X, base, DEFAULT_VEHICLE, maneuvers, names, cv_names=list(REDUCED_CVS)).omc
    objective = Objective.create(crit.values, [crit.weights[n] for n in names], None, names)
    objective = objective.with_ranges_from(Y)
    group_of = [get_omc(n).maneuver for n in names]

    def report(label: str, tires: MFParameterBatch) -> None:
        o = evaluate(tires, None, DEFAULT_VEHICLE, maneuvers, names).omc
        terms = np.abs((o[0] - objective.targets) / objective.ranges) * objective.weights * 100
        per = [float(np.nansum(terms[[i for i, g in enumerate(group_of) if g == m]]))
               for m in maneuvers]  # fmt: skip
        short = {"ramp_steer": "ramp", "single_sine": "sine", "step_steer": "step",
                 "frequency_response": "freq", "straight_braking": "brake"}  # fmt: skip
        cols = " ".join(f"{short.get(m, m)} {v:4.2f}" for m, v in zip(maneuvers, per, strict=True))
        print(f"{label:<37} Err {float(objective.error(o)[0]):6.2f}  {cols}", flush=True)

    clone, used, _why = clone_on_base(real, base)
    report("real", real)
    report(f"clone ({len(used)} CVs)", clone)
    before, old, _why = clone_on_base(real, base, SVYK_NEW)
    report(f"clone, before the S_Vyk CVs ({len(old)})", before)
    for label, prefixes in GROUPS.items():
        values = {k: float(v[0]) for k, v in clone.values.items()}
        values.update({k: float(v[0]) for k, v in real.values.items() if k.startswith(prefixes)})
        report(f"clone + {label}", MFParameterBatch.from_dict(values))
    # RVY5 (the slip shape beyond the two slips the CVs fix) is the base's: how much it matters
    for rvy5 in (1.0, 0.5, float(real.values["RVY5"][0])):
        values = {k: float(v[0]) for k, v in base.values.items()}
        values["RVY5"] = rvy5
        b5 = MFParameterBatch.from_dict(values)
        report(f"clone on a base with RVY5 = {rvy5:g}", clone_on_base(real, b5)[0])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Write ``synthetic_ratings.csv``: 12 variants of the MF 6.1 sample tire with *invented*
driver ratings, to show ``tireopt ratings`` end to end (no real ratings ship with tireopt).

The variants scale the sample's cornering stiffness, peak friction and aligning-torque trail
(cv_to_mf on the real tire, Sobol points, seed 0); their OMC are simulated on the default car
(ramp steer + step steer). The invented rating rewards grip and a quick yaw response:
``rating = 6 + 1.0 z(ay_max) - 0.7 z(step_yaw_response_time) + N(0, 0.1)`` with ``z`` the
standardised value over the 12 tires, rounded to 0.1 as a driver would give it.

Run: ``.venv/bin/python examples/ratings/make_synthetic.py``.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import numpy as np
from scipy.stats import qmc

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1]))

from sim.evaluation import evaluate  # noqa: E402
from sim.tire.cv_translate import cv_to_mf, mf_to_cv  # noqa: E402
from sim.tire.parameters import MFParameterBatch  # noqa: E402
from sim.tire.tir_io import read_tir  # noqa: E402

TIRE = HERE.parents[2] / "shared" / "tires" / "MagicFormula61_Paramerters.tir"
CVS = ["ky_nom", "mu_y_nom", "trail_nom"]
OMC = ["ay_max", "beta_delta_4", "dbeta_day", "understeer_gradient", "yaw_gain_ramp",
       "step_yaw_response_time", "step_yaw_overshoot", "step_beta_gain"]  # fmt: skip


def main() -> None:
    base = MFParameterBatch.from_dict(dict(read_tir(TIRE).params))
    own = mf_to_cv(base, CVS)[0]
    u = qmc.Sobol(len(CVS), seed=0).random(16)[:12]
    X = own * (0.85 + 0.3 * u)  # +-15 % around the real tire
    tires = cv_to_mf(X, base, CVS)
    ev = evaluate(tires.params, omc=OMC, maneuvers=["ramp_steer", "step_steer"])
    values = ev.omc
    z = (values - values.mean(axis=0)) / values.std(axis=0, ddof=1)
    rng = np.random.default_rng(0)
    rating = 6 + 1.0 * z[:, 0] - 0.7 * z[:, OMC.index("step_yaw_response_time")]
    rating = np.round(rating + 0.1 * rng.standard_normal(len(rating)), 1)
    with (HERE / "synthetic_ratings.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["label", *OMC, "rating"])
        for i in range(len(rating)):
            w.writerow([f"variant {i + 1}", *(f"{v:.6g}" for v in values[i]), f"{rating[i]:.1f}"])
    print(f"wrote {HERE / 'synthetic_ratings.csv'}")


if __name__ == "__main__":
    main()

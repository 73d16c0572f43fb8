"""The validation's floor: a real tire's own CVs, carried onto the generic base, against the
real tire's simulated OMC (ADR 0009; ``benchmarks/validation_floor.py`` prints the table).

The reference is the real MF 6.1 sample tire driven through the five validation maneuvers on
the default car; errors use the validation's criteria, weights and the ranges of a 64-point
Sobol' design of the eight ``REDUCED_CVS`` on the generic base.
"""

from __future__ import annotations

from pathlib import Path

import pytest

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
from sim.tire.cv_catalogue import default_bounds
from sim.tire.tir_io import parse_tir, read_tir
from sim.vehicle.parameters import DEFAULT_VEHICLE

REAL = (
    Path(__file__).resolve().parents[2].parent
    / "shared"
    / "tires"
    / ("MagicFormula61_Paramerters.tir")
)
SVYK_SHAPE = ("fy_kappa_induced_camber", "fy_kappa_induced_load", "kappa_induced_slip_ratio",
              "kappa_induced_alpha_ratio")  # fmt: skip


@pytest.fixture(scope="module")
def floor_case():
    real_file = read_tir(REAL)
    real = real_file.to_batch()
    base = parse_tir(neutral_base_text(real_file)).to_batch()
    crit = reference_criteria(real, DEFAULT_VEHICLE, VALIDATION_MANEUVERS)
    names = list(crit.names)
    lb, ub = default_bounds(list(REDUCED_CVS))
    X = sample("metamodel", lb, ub, 64, 0)
    Y = evaluate(X, base, DEFAULT_VEHICLE, list(VALIDATION_MANEUVERS), names,
                 cv_names=list(REDUCED_CVS)).omc  # fmt: skip
    objective = Objective.create(crit.values, [crit.weights[n] for n in names], None, names)
    return real, base, names, objective.with_ranges_from(Y)


def _clone_error(floor_case, drop: tuple[str, ...] = ()) -> float:
    real, base, names, objective = floor_case
    clone, _used, why = clone_on_base(real, base, drop)
    assert not why, why
    o = evaluate(clone, None, DEFAULT_VEHICLE, list(VALIDATION_MANEUVERS), names).omc
    return float(objective.error(o)[0])


def test_real_cvs_on_the_generic_base_reach_the_floor(floor_case) -> None:
    """With the κ-induced side force's five CVs the clone of every catalogue CV misses the real
    tire's OMC by less than 8 % (Err, the optimizer's objective); without its four shape CVs
    the floor rises by more than 5 points (it nearly doubles: the catalogue's other CVs cannot
    stand in for the shape of S_Vyκ)."""
    with_shape = _clone_error(floor_case)
    without = _clone_error(floor_case, drop=SVYK_SHAPE)
    assert with_shape < 8.0, with_shape
    assert without - with_shape > 5.0, (with_shape, without)


def test_the_real_tire_itself_scores_zero(floor_case) -> None:
    real, _base, names, objective = floor_case
    o = evaluate(real, None, DEFAULT_VEHICLE, list(VALIDATION_MANEUVERS), names).omc
    assert float(objective.error(o)[0]) == pytest.approx(0.0, abs=1e-9)

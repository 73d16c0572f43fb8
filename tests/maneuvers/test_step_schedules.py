"""Step schedules (ADR 0022): where each scheduled maneuver takes its fine step, and what the
schedule costs in accuracy against uniform fine steps."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.evaluation import evaluate
from sim.maneuvers.catalogue import (
    MANEUVERS,
    FrequencyResponse,
    ScheduledManeuver,
    SingleSine,
    StepSteer,
)
from sim.tire.tir_io import read_tir
from tests.paths import MF52_TIR, MF61_TIR

SCHEDULED = [cls for cls in MANEUVERS.values() if issubclass(cls, ScheduledManeuver)]


def _steering_changes(m, t: np.ndarray) -> np.ndarray:
    """Times (of ``t``) at which the maneuver's steering input is not constant: the programme
    differenced on the fine uniform grid (independent of the schedule)."""
    p = type(m)(**{**m.model_dump(), "coarse_dt_s": None}).program(np.array([0.1]))
    dh = p.delta_h[0, ::2]  # the step ends of the uniform grid
    grid = np.arange(dh.size) * m.dt_s
    moving = np.abs(np.diff(dh)) > 1e-12
    return np.interp(t, grid[1:], moving.astype(float)) > 0


@pytest.mark.parametrize("cls", SCHEDULED, ids=lambda c: c.name)
def test_schedule_covers_the_run_in_whole_steps_and_is_fine_while_the_steering_changes(cls):
    m = cls()
    units = m.schedule()
    assert units.sum() == round(m.duration_s() / m.dt_s)
    assert units.min() == 1 and units.max() == m.coarse_multiple() > 1
    ends = np.concatenate([[0], np.cumsum(units)]) * m.dt_s
    mids = 0.5 * (ends[:-1] + ends[1:])
    # a step longer than dt_s never spans a change of the steering, except where the
    # maneuver's own rule allows it (the slow part of the sweep)
    long = units > 1
    changing = _steering_changes(m, mids)
    if cls is FrequencyResponse:
        f_inst = m.f_start_hz * (m.f_end_hz / m.f_start_hz) ** (
            np.clip(mids - m.t_start_s, 0.0, m.sweep_s) / m.sweep_s
        )
        assert np.all(f_inst[long & changing] <= m.coarse_below_hz + 1e-9)
        # the fine part starts where the sweep passes coarse_below_hz and lasts to the end
        tau = math.log(m.coarse_below_hz / m.f_start_hz) / math.log(m.f_end_hz / m.f_start_hz)
        fine_from = m.t_start_s + tau * m.sweep_s
        assert np.all(units[ends[:-1] >= fine_from + m.coarse_multiple() * m.dt_s] == 1)
    else:
        assert not np.any(long & changing)
        ((lo, hi),) = m.fine_windows()
        inside = (ends[:-1] >= lo) & (ends[1:] <= hi)
        assert np.all(units[inside] == 1)


def test_frequency_response_schedule_saves_a_fifth_of_the_steps():
    """The sweep spends most of its time at low frequencies: below 0.4 Hz is 46 % of it
    (ln 4 / ln 20), taken at twice the step, as is the straight running before it."""
    m = FrequencyResponse()
    uniform = FrequencyResponse(coarse_dt_s=None).schedule().size
    share = math.log(m.coarse_below_hz / m.f_start_hz) / math.log(m.f_end_hz / m.f_start_hz)
    lead = m.t_start_s / m.duration_s()
    expected = uniform * (1.0 - 0.5 * (share * m.sweep_s / m.duration_s() + lead))
    assert m.schedule().size == pytest.approx(expected, abs=3)
    assert m.schedule().size < 0.8 * uniform


@pytest.mark.parametrize("tir", [MF61_TIR, MF52_TIR], ids=["mf61", "mf52"])
@pytest.mark.parametrize("cls", [StepSteer, SingleSine, FrequencyResponse], ids=lambda c: c.name)
def test_schedule_keeps_every_criterion_within_a_tenth_of_a_percent_of_uniform_steps(cls, tir):
    """Issue #25's rule: the schedule moves no OMC by more than 0.1 % against uniform steps
    ``dt_s`` -- except the step steer's yaw overshoot, a small difference of two close values
    (≈ 0.6 % overshoot), held to 0.5 % of itself, i.e. 3e-5 absolute (ADR 0022)."""
    tire = read_tir(tir).to_batch()
    sched = evaluate(tire, maneuvers=[cls()])
    uniform = evaluate(tire, maneuvers=[cls(coarse_dt_s=None)])
    assert sched.names == uniform.names
    present = np.isfinite(uniform.omc[0])
    np.testing.assert_array_equal(np.isfinite(sched.omc[0]), present)
    assert present.sum() >= 5
    for j in np.flatnonzero(present):
        a, b = sched.omc[0, j], uniform.omc[0, j]
        limit = 5e-3 if sched.names[j] == "step_yaw_overshoot" else 1e-3
        assert abs(a - b) <= limit * abs(b), f"{sched.names[j]}: {a} vs {b}"

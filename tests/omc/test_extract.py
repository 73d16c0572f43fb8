"""extract(): run validation, selection, failed individuals and the OMCValues container."""

from __future__ import annotations

import numpy as np
import pytest

from sim.maneuvers.run import ManeuverRun
from sim.omc import OMCValues, extract, get_omc, omc_names
from tests.omc.synthetic import VEHICLE, fail, make_run
from tests.omc.test_braking import bit_run, brake_run

pytestmark = pytest.mark.filterwarnings("error")


@pytest.fixture(scope="module")
def run():
    return brake_run()


def test_selection_and_columns(run):
    res = extract(run, ["mfdd", "stopping_distance"])
    assert res.names == ("mfdd", "stopping_distance")
    assert res.values.shape == (3, 2) and res.reasons.shape == (3, 2)
    assert res.reasons.dtype.kind == "U"
    np.testing.assert_array_equal(res.column("mfdd"), res.values[:, 0])
    all_ = extract(run)
    assert all_.names == tuple(omc_names("straight_braking"))
    np.testing.assert_array_equal(all_.column("mfdd"), res.column("mfdd"))
    with pytest.raises(KeyError, match="not extracted; columns: mfdd, stopping_distance"):
        res.column("braking_lateral_drift")


def test_display_and_concatenate(run):
    braking = extract(run, ["mfdd"])
    turn = extract(bit_run(), ["bit_beta_change"])
    both = OMCValues.concatenate([braking, turn])
    assert both.names == ("mfdd", "bit_beta_change")
    disp = both.display()
    np.testing.assert_allclose(
        disp[:, 1], turn.values[:, 0] * get_omc("bit_beta_change").display_factor
    )
    np.testing.assert_array_equal(disp[:, 0], braking.values[:, 0])
    with pytest.raises(ValueError, match="more than one part"):
        OMCValues.concatenate([braking, braking])


def test_wrong_maneuver_and_foreign_criteria(run):
    with pytest.raises(ValueError, match="'ay_max' not defined for a 'straight_braking' run"):
        extract(run, ["mfdd", "ay_max"])
    odd = ManeuverRun("slalom", run.t, run.signals, run.status, run.reasons, VEHICLE)
    with pytest.raises(ValueError, match="unknown maneuver 'slalom'"):
        extract(odd)
    with pytest.raises(ValueError, match="unknown OMC 'nope'"):
        extract(run, ["nope"])


def test_missing_signal_meta_and_bad_time(run):
    sig = dict(run.signals)
    del sig["s"]
    no_s = ManeuverRun(run.maneuver, run.t, sig, run.status, run.reasons, VEHICLE, {}, run.meta)
    with pytest.raises(ValueError, match="straight_braking run: missing signal\\(s\\) 's'"):
        extract(no_s)
    no_meta = ManeuverRun(run.maneuver, run.t, run.signals, run.status, run.reasons, VEHICLE)
    with pytest.raises(ValueError, match="missing meta key\\(s\\) 't_event', 'speed'"):
        extract(no_meta)
    t_bad = run.t.copy()
    t_bad[5] += 0.003
    bad = ManeuverRun(
        run.maneuver, t_bad, run.signals, run.status, run.reasons, VEHICLE, {}, run.meta
    )
    with pytest.raises(ValueError, match="not uniformly increasing"):
        extract(bad)
    short_sig = {k: v[:, :-1] for k, v in run.signals.items()}
    bad = ManeuverRun(
        run.maneuver, run.t, short_sig, run.status, run.reasons, VEHICLE, {}, run.meta
    )
    with pytest.raises(ValueError, match="signal 'vx' has shape"):
        extract(bad)


def test_failed_individuals_get_the_run_reason(run):
    res = extract(run)
    bad = fail(fail(run, 0, 1.0, "spin-out (|beta| > 0.5 rad)"), 2, 1.0, "")
    out = extract(bad)
    assert np.all(np.isnan(out.values[[0, 2]]))
    assert set(out.reasons[0]) == {"spin-out (|beta| > 0.5 rad)"}
    assert set(out.reasons[2]) == {"run failed (status 1)"}
    np.testing.assert_array_equal(out.values[1], res.values[1])
    assert set(out.reasons[1]) == {""}


def test_non_finite_per_individual_meta_is_missing():
    t = np.arange(501) * 0.01
    v = np.where(t > 0.5, 27.0 - 9.0 * (t - 0.5), 27.0)
    v[v < 1.0] = np.nan
    run = make_run(
        "straight_braking", t, {"vx": np.array([v, v])}, {"t_event": [0.5, np.nan], "speed": 27.0}
    )
    out = extract(run, ["mfdd"])
    assert np.isnan(out.values[1, 0]) and "meta 't_event' is not finite" in out.reasons[1, 0]

"""Speed of the batched vehicle simulation against the CommonRoad multi-body peer (a script).

Measures, in one run on this machine (CPU time by ``time.process_time``, i.e. summed over
threads, so parallel threads do not flatter the figure):

1. **ours**: 120 different tires (the MF 6.1 sample with ±10 % random scalings of cornering
   stiffness and friction, lateral and longitudinal) on the default car through the default
   maneuver set (ramp steer, single sine, step steer, frequency response, straight braking) with
   :func:`sim.maneuvers.runner.run_maneuvers` (recording what the OMC read, ``signals="omc"``,
   as :func:`sim.evaluation.evaluate` does) plus OMC extraction: simulated vehicle-seconds per
   CPU-second, per maneuver and in total (amplitude calibration and extraction included in the
   total);
2. **peer**: the CommonRoad MB model (``commonroad-vehicle-models``, pure Python right-hand
   side, ``scipy.integrate.odeint`` with ``hmax`` = 10 ms, see ``tests/peer/commonroad_mb.py``)
   with its BMW 320i parameters through the same steering programmes (road-wheel angle
   δ_H / i_s with the amplitudes our calibration found for the base tire), one vehicle at a
   time as the package is used; its ramp steer is cut at 24 s, before its model leaves the
   quasi-steady range (notes §4.1), and it has no slip controller, so braking is not run;
3. the ratio, and where our time goes: the cost of one tire evaluation inside the compiled
   loop against the cost of one integration step.

Run: ``make bench-sim`` or ``.venv/bin/python benchmarks/bench_sim.py [--batch 120]``.
Targets (issue #25): ≥ 5,000 vehicle-seconds per CPU-second and ≥ 500× the peer
(issue #3's were 1,000 and 100×).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from sim.maneuvers.catalogue import DEFAULT_MANEUVERS, maneuver_settings  # noqa: E402
from sim.maneuvers.runner import run_maneuvers  # noqa: E402
from sim.omc import extract  # noqa: E402
from sim.tire.tir_io import read_tir  # noqa: E402
from sim.vehicle.double_track import simulate  # noqa: E402
from sim.vehicle.parameters import DEFAULT_VEHICLE  # noqa: E402

TIRE = REPO.parent / "shared" / "tires" / "MagicFormula61_Paramerters.tir"
PEER_RAMP_END = 24.0  #: s, the peer's ramp steer stays quasi-steady until ~26 s


def tire_batch(b: int, seed: int = 1):
    """``b`` tires: the MF 6.1 sample with ±10 % scalings of K_y, μ_y, K_x, μ_x."""
    base = read_tir(TIRE).to_batch().tile(b)
    rng = np.random.default_rng(seed)
    scale = {k: rng.uniform(0.9, 1.1, b) for k in ("LKY", "LMUY", "LKX", "LMUX")}
    return base.replace(**{k: base[k] * v for k, v in scale.items()})


def simulated_seconds(run) -> float:
    """Vehicle-seconds integrated in a run (up to each individual's end or failure)."""
    dt = float(run.t[1] - run.t[0])
    finite = np.isfinite(next(iter(run.signals.values()))).sum(axis=1)
    return float(np.maximum(finite - 1, 0).sum() * dt)


def ours(b: int) -> tuple[dict[str, tuple[float, float]], float, float, dict]:
    """Per maneuver (vehicle-s, CPU-s), total vehicle-s and total CPU-s (incl. calibration)."""
    tires = tire_batch(b)
    run_maneuvers(tires.take([0, 1]), DEFAULT_VEHICLE, DEFAULT_MANEUVERS, signals="omc")  # JIT
    c0 = time.process_time()
    runs = run_maneuvers(tires, DEFAULT_VEHICLE, DEFAULT_MANEUVERS, signals="omc")
    for run in runs.values():
        extract(run)
    total_cpu = time.process_time() - c0
    per = {}
    for name in DEFAULT_MANEUVERS:  # kernel-only time per maneuver, re-run with the amplitudes
        m = maneuver_settings(name)
        amp = runs[name].meta.get("delta_h_amplitude")
        p = m.program(None if m.calibration() is None else np.nan_to_num(amp))
        c0 = time.process_time()
        res = simulate(tires, DEFAULT_VEHICLE, p.delta_h, p.v0, dt=p.dt, v_ref=p.v_ref,
                       brake_decel=p.brake_decel, stop_speed=p.stop_speed,
                       end_ay_drop=p.end_ay_drop, record=("vx",), half_steps=True,
                       steps=p.steps)  # fmt: skip
        cpu = time.process_time() - c0
        finite = np.isfinite(res.signals["vx"]).sum(axis=1)
        per[name] = (float(np.maximum(finite - 1, 0).sum() * p.dt), cpu)
    total_sim = sum(simulated_seconds(r) for r in runs.values())
    base_amp = {n: r.meta.get("delta_h_amplitude") for n, r in runs.items()}
    return per, total_sim, total_cpu, base_amp


def peer(base_amp: dict) -> dict[str, tuple[float, float]]:
    """The CommonRoad MB model, one vehicle, same steering programmes (road-wheel angle)."""
    from tests.peer import commonroad_mb as cr

    out = {}
    for name in DEFAULT_MANEUVERS:
        if name == "straight_braking":
            continue
        m = maneuver_settings(name, {"dt_s": 0.01})
        amp = base_amp.get(name)
        p = m.program(None if amp is None else np.asarray(amp)[:1])
        t = np.arange(p.delta_h.shape[1]) * (0.5 * p.dt)
        delta = p.delta_h[0] / DEFAULT_VEHICLE.steering_ratio
        keep = t <= PEER_RAMP_END if name == "ramp_steer" else slice(None)
        t, delta = t[keep], delta[keep]
        c0 = time.process_time()
        cr.run_mb(t, delta, p.v0)
        out[name] = (float(t[-1]), time.process_time() - c0)
    return out


def step_cost(b: int) -> tuple[float, float]:
    """µs per integration step per vehicle and µs per tire evaluation in a compiled loop."""
    from sim.tire import mf_index

    tires = tire_batch(b)
    n = 2000
    t = np.arange(2 * n + 1) * 0.005
    dh = np.deg2rad(40.0) * np.sin(2 * np.pi * 0.5 * t)
    simulate(tires.take([0]), DEFAULT_VEHICLE, dh, 22.2, dt=0.01, half_steps=True)
    c0 = time.process_time()
    simulate(tires, DEFAULT_VEHICLE, dh, 22.2, dt=0.01, half_steps=True, record=("vx",))
    per_step = (time.process_time() - c0) / (b * n) * 1e6
    from sim.vehicle.dt_kernel import _tires  # the vehicle's own (vectorised) tire loop

    k = 4 * b
    pt = np.ascontiguousarray(np.repeat(tires.matrix(mf_index.NAMES), 4, axis=0).T)
    rng = np.random.default_rng(0)
    ins = (rng.uniform(2000, 6000, k), rng.uniform(-0.05, 0.05, k), rng.uniform(-0.1, 0.1, k),
           rng.uniform(-0.03, 0.0, k), np.full(k, 22.0),
           np.full(k, tires["INFLPRES"][0]))  # fmt: skip
    outs = [np.empty(k) for _ in range(5)]
    is52 = np.zeros(k, dtype=np.bool_)
    _tires(pt, is52, *ins, *outs)
    reps = 2000
    c0 = time.process_time()
    for _ in range(reps):
        _tires(pt, is52, *ins, *outs)
    per_eval = (time.process_time() - c0) / (reps * k) * 1e6
    return per_step, per_eval


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batch", type=int, default=120, help="number of tires B")
    args = parser.parse_args()
    per, total_sim, total_cpu, amps = ours(args.batch)
    theirs = peer(amps)
    print(f"{'maneuver':<20} {'ours veh-s/CPU-s':>17} {'peer veh-s/CPU-s':>17} {'ratio':>8}")
    peer_sim = peer_cpu = 0.0
    for name, (sim_s, cpu) in per.items():
        mine = sim_s / cpu
        if name in theirs:
            ps, pc = theirs[name]
            peer_sim, peer_cpu = peer_sim + ps, peer_cpu + pc
            print(f"{name:<20} {mine:17.0f} {ps / pc:17.1f} {mine / (ps / pc):8.0f}")
        else:
            print(f"{name:<20} {mine:17.0f} {'(no ABS)':>17} {'—':>8}")
    rate = total_sim / total_cpu
    peer_rate = peer_sim / peer_cpu
    print(
        f"{'default set, total':<20} {rate:17.0f} {peer_rate:17.1f} {rate / peer_rate:8.0f}"
        f"   (ours incl. calibration + OMC extraction; B = {args.batch}, "
        f"{total_sim:.0f} vehicle-s in {total_cpu:.2f} CPU-s)"
    )
    per_step, per_eval = step_cost(args.batch)
    print(
        f"one ETD3RK step: {per_step:.2f} µs per vehicle; one tire evaluation in the vehicle's "
        f"vectorised tire loop: {per_eval:.3f} µs → 12 per step = {12 * per_eval / per_step:.0%} "
        "of the step"
    )
    ok = rate >= 5000 and rate / peer_rate >= 500
    print("targets (>= 5000 vehicle-s/CPU-s, >= 500x peer):", "met" if ok else "NOT met")


if __name__ == "__main__":
    main()

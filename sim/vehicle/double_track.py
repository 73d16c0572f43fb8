"""Batched double-track (four-wheel) handling model: the public front end.

Axes ISO 8855 (x forward, y left, z up, yaw and roll by the right-hand rule);
tires in ISO-W through :func:`sim.tire.mf_kernel.mf_eval`. SI units inside;
the steering-wheel angle δ_H is an input in rad.

States per individual (:data:`sim.vehicle.dt_kernel.STATE_NAMES`): v_x, v_y, r;
wheel spins ω_FL..RR; transient slip angles α'_i and slip ratios κ'_i
(first-order relaxation ``σ dα'/dt = |v_l| (α - α')``, Pacejka 2012 §7.2, with
the tire's own σ_α, σ_κ at the static load); path X, Y, ψ; body roll φ, φ̇;
lagged accelerations a_x,f, a_y,f (time constant :data:`LOAD_LAG`, breaks the
algebraic loop F_z(a(F_z))); the speed controller's integral; distance s.

Equations (``../shared/design/vehicle-and-maneuvers-notes.md`` §1.2):

* wheel velocities ``v_x,i = v_x - y_i r``, ``v_y,i = v_y + x_i r``, rotated into
  the wheel axes by δ_i = δ_H / i_s + toe_i (front) or toe_i (rear);
* kinematic slips ``α_i = atan(v_s,i / |v_l,i|)`` (ISO-W: a wheel moving to its
  left has α > 0 and gets F_y < 0) and ``κ_i = (ω_i R_e,i - v_l,i) / max(|v_l,i|, V_MIN)``;
* body ``m (v̇_x - r v_y) = Σ F_X,i - ½ ρ c_w A v_x |v_x|``, ``m (v̇_y + r v_x) = Σ F_Y,i``,
  ``I_z ṙ = Σ (x_i F_Y,i - y_i F_X,i) + Σ M_z,i``;
* roll ``I_xx φ̈ = m h' (a_y + g φ) - K_φ φ - D_φ φ̇`` (h' = CoG height above the
  roll axis); the elastic roll moment ``K_φi φ + D_φi φ̇`` of each axle plus the
  geometric part through its roll centre give the lateral load transfer
  (:func:`sim.vehicle.load_transfer.wheel_loads_with_roll`); longitudinal
  transfer ``m a_x h / L`` is quasi-static (no pitch DOF);
* inclination ``γ_W,i = γ_static,i + (∂γ/∂φ)_i φ`` (ISO-W positive γ tilts the
  wheel top towards -y, which body roll φ > 0 also does);
* wheels ``I_w ω̇_i = T_drive,i - T_brake,i - R_e,i F_x,i + M_y,i``; drive from a
  PI speed controller (split by ``drive_share_front``), brake torque from the
  demanded deceleration (split by ``brake_share_front``), limited per wheel by
  an ideal slip controller (ABS-like) that holds the kinematic slip at the
  tire's own peak-F_x slip κ* (static load) when the demand exceeds it.

Why a roll degree of freedom rather than a quasi-static roll angle: the
transient criteria (step and single-sine response times, yaw-rate overshoot,
the 1 Hz phase) depend on when load moves across the axles, and the roll mode
of a car (1.5–2.5 Hz, ζ ≈ 0.2–0.4) lies inside the 0.1–2 Hz band they measure;
it costs two states and no extra tire evaluation.

Integration: ETD3RK exponential Runge–Kutta (:mod:`sim.vehicle.dt_kernel`); an individual
whose state becomes non-finite, spins out (|β| > :data:`SPIN_BETA`), stalls or
locks a wheel unintentionally is frozen with a reason; the others continue.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from sim.tire import mf_index
from sim.tire.magic_formula import evaluate
from sim.tire.parameters import MFParameterBatch
from sim.vehicle import dt_kernel as kern
from sim.vehicle.dt_kernel import (
    LOAD_LAG,
    N_STATE,
    SIGNAL_NAMES,
    SPIN_BETA,
    STATE_NAMES,
    STATUS_LOCKUP,
    STATUS_NONFINITE,
    STATUS_OK,
    STATUS_REASONS,
    STATUS_SPIN,
    STATUS_STALLED,
    STATUS_STOPPED,
)
from sim.vehicle.load_transfer import roll_axis_arm
from sim.vehicle.parameters import VehicleParameters
from sim.vehicle.resample import onto_grid_all

__all__ = [
    "LOAD_LAG",
    "SIGNAL_NAMES",
    "SPIN_BETA",
    "STATE_NAMES",
    "STATUS_LOCKUP",
    "STATUS_NONFINITE",
    "STATUS_OK",
    "STATUS_SPIN",
    "STATUS_STALLED",
    "SimulationResult",
    "TireSet",
    "simulate",
]

#: Default integration step [s] (``docs/vehicle-convergence.md``).
DEFAULT_DT = 0.01

#: One tire batch on all four wheels, or ``(front, rear)`` batches of equal size.
TireSet = MFParameterBatch | tuple[MFParameterBatch, MFParameterBatch]


def vehicle_vector(v: VehicleParameters) -> np.ndarray:
    """The scalar vehicle parameters in the kernel's layout (SI)."""
    k = kern
    share = v.roll_stiffness_front_share
    values = {
        k.V_M: v.mass, k.V_IZ: v.yaw_inertia, k.V_LF: v.lf, k.V_LR: v.lr, k.V_H: v.cog_height,
        k.V_TF: v.track_front, k.V_TR: v.track_rear, k.V_IS: v.steering_ratio,
        k.V_HRCF: v.roll_centre_front, k.V_HRCR: v.roll_centre_rear, k.V_IW: v.wheel_inertia,
        k.V_DRAG: 0.5 * v.air_density * v.drag_area, k.V_DRIVE_F: v.drive_share_front,
        k.V_BRAKE_F: v.brake_share_front, k.V_IXX: v.roll_inertia,
        k.V_KF: v.roll_stiffness_front, k.V_KR: v.roll_stiffness_rear,
        k.V_DF: v.roll_damping_total * share, k.V_DR: v.roll_damping_total * (1 - share),
        k.V_HP: roll_axis_arm(v.lf, v.lr, v.cog_height, v.roll_centre_front, v.roll_centre_rear),
    }  # fmt: skip
    if sorted(values) != list(range(k.N_VEH)):  # every slot of the layout is set
        raise AssertionError("vehicle_vector: layout and values disagree")
    out = np.empty(k.N_VEH)
    for index, value in values.items():
        out[index] = value
    return out


def wheel_geometry(v: VehicleParameters) -> np.ndarray:
    """Per-wheel (FL, FR, RL, RR) rows: x, y, static steer (toe), static γ_W, dγ_W/dφ."""
    side = np.array([1.0, -1.0, 1.0, -1.0])
    x = np.array([v.lf, v.lf, -v.lr, -v.lr])
    y = side * np.array([v.track_front, v.track_front, v.track_rear, v.track_rear]) / 2
    toe = np.deg2rad([v.static_toe_front_deg] * 2 + [v.static_toe_rear_deg] * 2)
    camber = np.deg2rad([v.static_camber_front_deg] * 2 + [v.static_camber_rear_deg] * 2)
    per_roll = np.array([v.camber_per_roll_front] * 2 + [v.camber_per_roll_rear] * 2)
    # toe-in steers the left wheel to the right (negative) and the right wheel to the left
    return np.stack([x, y, -side * toe, -side * camber, per_roll])


@dataclass(frozen=True)
class SimulationResult:
    """Time signals of ``B`` individuals: ``signals[name]`` has shape ``(B, n_t)``.

    ``status`` (B,) is :data:`STATUS_OK` for a completed run (including one that
    ended normally at the requested stop speed: ``t_end[b]`` is then finite);
    otherwise the run was frozen at the first bad step (signals NaN afterwards)
    and ``reasons[b]`` says why.
    """

    t: np.ndarray
    signals: dict[str, np.ndarray]
    status: np.ndarray
    reasons: list[str]
    t_end: np.ndarray


def _per_wheel(tires: TireSet) -> tuple[MFParameterBatch, MFParameterBatch]:
    if isinstance(tires, MFParameterBatch):
        return tires, tires
    front, rear = tires
    if front.size != rear.size:
        raise ValueError(f"tires: front ({front.size}) and rear ({rear.size}) batch sizes differ")
    return front, rear


def static_tire_quantities(tires: TireSet, vehicle: VehicleParameters, v0: float) -> dict:
    """Per wheel (B, 4) at the static load and speed ``v0``: R_e, σ_α, σ_κ, p, MF 5.2 flag,
    and the slip κ* of the peak braking force F_x(κ) (the slip controller's target)."""
    front, rear = _per_wheel(tires)
    f, r = vehicle.static_axle_loads
    kappa = -np.linspace(0.0, 0.4, 401)
    cols = []
    for batch, fz in ((front, f / 2), (rear, r / 2)):
        base = evaluate(batch, fz, 0.0, 0.0, 0.0, v0)
        curve = evaluate(batch, fz, kappa[None, :], 0.0, 0.0, v0, extras=False)
        peak = kappa[np.argmin(curve.Fx, axis=1)]
        pres = batch["INFLPRES"]
        cols.append((base.Re, base.sigmay, base.sigmax, pres, peak, batch.version == "5.2"))
    out = {}
    for j, key in enumerate(("re", "sigma_alpha", "sigma_kappa", "pressure", "kappa_peak")):
        a = np.asarray(cols[0][j], dtype=float).reshape(-1)
        b = np.asarray(cols[1][j], dtype=float).reshape(-1)
        out[key] = np.ascontiguousarray(np.stack([a, a, b, b], axis=1))
    out["is52"] = np.array([[cols[0][5]] * 2 + [cols[1][5]] * 2] * front.size, dtype=np.bool_)
    return out


def _to_half_steps(x: np.ndarray) -> np.ndarray:
    """Linear interpolation of samples at ``k dt`` onto ``j dt/2`` (last axis; NaN kept)."""
    out = np.empty((*x.shape[:-1], 2 * x.shape[-1] - 1))
    out[..., 0::2] = x
    out[..., 1::2] = 0.5 * (x[..., :-1] + x[..., 1:])
    return np.ascontiguousarray(out)


def _input_row(name: str, value, n: int, default: float) -> np.ndarray:
    if value is None:
        return np.full(n, default)
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        return np.full(n, float(arr))
    if arr.shape != (n,):
        raise ValueError(f"{name}: expected a scalar or shape ({n},), got {arr.shape}")
    return np.ascontiguousarray(arr)


def simulate(
    tires: TireSet,
    vehicle: VehicleParameters,
    delta_h: np.ndarray,
    v0: float,
    *,
    dt: float = DEFAULT_DT,
    record_every: int = 1,
    v_ref: float | np.ndarray | None = None,
    brake_decel: float | np.ndarray | None = None,
    abs_control: bool = True,
    stop_speed: float = 0.0,
    end_ay_above: float = 0.0,
    end_ay_drop: float = 0.0,
    record: tuple[str, ...] | None = None,
    half_steps: bool = False,
    steps: np.ndarray | None = None,
) -> SimulationResult:
    """Integrate ``B`` vehicles through a prescribed steering and speed/brake programme.

    Parameters
    ----------
    tires:
        ``B`` tire parameter sets mounted on all four wheels of vehicle ``b``, or a
        ``(front, rear)`` pair of batches of size ``B`` (per-axle tires).
    vehicle:
        The vehicle (same for every individual).
    delta_h:
        Steering-wheel angle [rad] at ``t = k dt``, ``k = 0 .. n``: shape ``(n+1,)``
        shared by all individuals, or ``(B, n+1)``.
    v0:
        Initial speed [m/s] (straight running, wheels free rolling).
    dt:
        Integration step [s].
    record_every:
        Record the signals every this many steps.
    v_ref:
        Speed-controller target [m/s], scalar or ``(n+1,)``; NaN switches the
        controller off (coasting). ``None``: hold ``v0`` throughout.
    brake_decel:
        Demanded deceleration [m/s²] ≥ 0, scalar or ``(n+1,)``; ``None``: no braking.
    abs_control:
        Limit the brake torque by the slip controller (otherwise wheels may lock,
        which freezes the individual with "unintended wheel lock-up").
    stop_speed:
        If > 0, an individual whose v_x falls below it ends normally.
    end_ay_above, end_ay_drop:
        If > 0, an individual ends normally once its |a_y| reaches ``end_ay_above``
        [m/s²] (a calibration ramp), or once |a_y| has fallen by the fraction
        ``end_ay_drop`` below its running maximum (past the limit of a ramp steer).
    record:
        Signal names to record (default all of :data:`SIGNAL_NAMES`); fewer
        signals save memory for large batches.
    half_steps:
        The inputs are sampled at ``t = j dt/2``, ``j = 0 .. 2n`` (the scheme's
        stage times); otherwise at ``t = k dt`` and linearly interpolated to the
        half steps (exact for piecewise-linear inputs with kinks on the grid).
    steps:
        A step schedule: ``n`` step sizes [s], each a whole multiple of ``dt``
        (:meth:`sim.maneuvers.catalogue.ManeuverSettings.schedule`). The inputs are then
        sampled at the schedule's step starts, middles and ends (``half_steps`` is
        implied), and the signals, computed at the step ends, are interpolated onto the
        uniform output grid ``t = k dt`` by :func:`sim.vehicle.resample.onto_grid_all` (exact
        where the steps are ``dt``). ``None``: uniform steps ``dt``.

    Returns
    -------
    SimulationResult
    """
    front, rear = _per_wheel(tires)
    b = front.size
    delta_h = np.asarray(delta_h, dtype=float)
    if delta_h.ndim == 1:
        delta_h = delta_h[None, :]
    if delta_h.ndim != 2 or delta_h.shape[0] not in (1, b):
        raise ValueError(f"delta_h: expected shape (n+1,) or ({b}, n+1), got {delta_h.shape}")
    m = delta_h.shape[1]
    if steps is not None:
        steps = np.ascontiguousarray(steps, dtype=float)
        units = np.rint(steps / dt)
        if (
            steps.ndim != 1
            or m != 2 * steps.size + 1
            or np.any(units < 1)
            or np.any(np.abs(steps - units * dt) > 1e-9 * dt)
        ):
            raise ValueError(
                f"steps: expected {(m - 1) // 2} whole multiples of dt = {dt:g} s matching the "
                f"inputs' {m} step starts, middles and ends"
            )
        if record_every != 1:
            raise ValueError(
                f"record_every: a step schedule records at every step end (got {record_every});"
                " the signals come out on the grid t = k dt"
            )
        half_steps = True
    if half_steps and m % 2 == 0:
        raise ValueError(f"delta_h: half-step inputs need an odd length 2n+1, got {m}")
    if not (dt > 0 and record_every >= 1):
        raise ValueError(f"dt: must be > 0 (got {dt}); record_every >= 1 (got {record_every})")
    vr = _input_row("v_ref", v_ref, m, v0)
    ab = _input_row("brake_decel", brake_decel, m, 0.0)
    if not half_steps:
        delta_h, vr, ab = _to_half_steps(delta_h), _to_half_steps(vr), _to_half_steps(ab)
    n = (delta_h.shape[1] - 1) // 2 + 1  # grid points
    hs = np.full(n - 1, float(dt)) if steps is None else steps
    if np.any(ab < 0):
        raise ValueError("brake_decel: must be >= 0 (a deceleration demand)")
    st = static_tire_quantities((front, rear), vehicle, v0)
    for key, label in (("sigma_alpha", "sigma_y"), ("sigma_kappa", "sigma_x"), ("re", "R_e")):
        bad = ~(st[key] > 0)
        if bad.any():
            raise ValueError(
                f"tires: {label} must be positive (tire {int(np.argwhere(bad)[0][0])}: "
                f"{st[key][bad][0]:g} m)"
            )
    x0 = np.zeros((b, N_STATE))
    x0[:, 0] = v0
    x0[:, 3:7] = v0 / st["re"]
    fm, rm = front.matrix(mf_index.NAMES), rear.matrix(mf_index.NAMES)
    pm = np.ascontiguousarray(np.stack([fm, fm, rm, rm], axis=1).reshape(4 * b, -1))
    n_rec = (n - 1) // record_every + 1
    names = SIGNAL_NAMES if record is None else tuple(record)
    unknown = [x for x in names if x not in SIGNAL_NAMES]
    if unknown:
        raise ValueError(f"record: unknown signal '{unknown[0]}'; known: {', '.join(SIGNAL_NAMES)}")
    sel = np.array([SIGNAL_NAMES.index(x) for x in names], dtype=np.int64)
    signals = np.empty((b, n_rec, sel.size))
    status = np.zeros(b, dtype=np.int64)
    end_step = np.zeros(b, dtype=np.int64)
    kern.integrate(
        x0, np.ascontiguousarray(delta_h), vr, ab, hs, int(record_every),
        vehicle_vector(vehicle), np.ascontiguousarray(wheel_geometry(vehicle)), pm, st["re"],
        st["sigma_alpha"], st["sigma_kappa"], st["pressure"], st["is52"], st["kappa_peak"],
        bool(abs_control), float(stop_speed), float(end_ay_above), float(end_ay_drop), sel,
        signals, status, end_step, numba.get_num_threads(),
    )  # fmt: skip
    if steps is None:
        t = np.arange(n_rec) * dt * record_every
        t_end = np.where(status == STATUS_STOPPED, end_step * dt, np.nan)
        sig = {name: signals[:, :, j] for j, name in enumerate(names)}
    else:
        nodes = np.concatenate([[0], np.cumsum(units)])  # step ends in units of dt
        t = np.arange(nodes[-1] + 1) * dt
        t_end = np.where(status == STATUS_STOPPED, nodes[end_step] * dt, np.nan)
        on_grid = onto_grid_all(nodes, signals)
        sig = {name: on_grid[j] for j, name in enumerate(names)}
    status = np.where(status == STATUS_STOPPED, STATUS_OK, status)
    return SimulationResult(t, sig, status, [STATUS_REASONS[int(s)] for s in status], t_end)

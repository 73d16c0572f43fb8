"""Synchronous simulations of the API (``POST /v1/simulations``) in processes of their own.

A request's simulation must not run on the event loop, must not be able to take the API
process's memory, and must stop at a wall-clock limit (issue 21). numba's compiled loop cannot
be interrupted in a thread, so each simulation runs in one of ``workers`` spawned processes
(:func:`services.executors.process_setup.init_simulation_process`: one compute thread, dies
with the API): a request takes an idle process, sends its inputs over a pipe and waits for the
answer at most ``timeout_s``; a process that overruns is killed and replaced, so only that
request is lost (504). A process that dies (out of memory) answers nothing: its request gets
503, the process is replaced. A new process first simulates a neutral tire once
(:func:`warm_up`: numba compiles or loads its kernels), and only then takes requests, so no
request's wall-clock limit pays for the compilation.

The inputs are plain data (``.tir`` parameter dicts, the vehicle's fields, the maneuvers and
OMC names), validated by the route before they are sent; :func:`run_simulation` is what the
process computes.
"""

from __future__ import annotations

import asyncio
import contextlib
import math
import multiprocessing as mp
import os
import threading
from dataclasses import dataclass
from multiprocessing.connection import Connection
from typing import Any

from services.evaluation import describe_exception
from services.executors.process_setup import init_simulation_process
from sim.evaluation import STATUS_LABELS, evaluate
from sim.maneuvers.runner import resolve
from sim.tire.parameters import MFParameterBatch
from sim.tire.tir_defaults import MF_DEFAULTS
from sim.vehicle.parameters import DEFAULT_VEHICLE, VehicleParameters


class SimulationTimeoutError(Exception):
    """The simulation did not finish within the wall-clock limit (its process was killed)."""


class SimulationFailedError(Exception):
    """The simulation's process died (killed, out of memory) or the simulation raised."""


class SimulationBusyError(Exception):
    """Every simulation process stayed busy for ``timeout_s``: the request was not started."""


@dataclass(frozen=True)
class SimulationInput:
    """What one simulation needs: tires (MF parameter dicts), vehicle fields, maneuvers
    ``[(name, settings)]`` and the OMC to extract (SI, ISO 8855)."""

    tires: list[dict[str, float]]
    vehicle: dict[str, Any] | None
    maneuvers: list[tuple[str, dict]]
    omc: list[str]


def run_simulation(inp: SimulationInput) -> dict:
    """``{omc, values, status, reasons}`` of the tires through the maneuvers (one batch)."""

    vehicle = DEFAULT_VEHICLE if inp.vehicle is None else VehicleParameters(**inp.vehicle)
    ev = evaluate(MFParameterBatch.from_dicts(inp.tires), None, vehicle,
                  resolve(list(inp.maneuvers)), list(inp.omc))  # fmt: skip
    return {
        "omc": list(ev.names),
        "values": [[v if math.isfinite(v) else None for v in map(float, row)] for row in ev.omc],
        "status": [STATUS_LABELS[int(x)] for x in ev.status],
        "reasons": list(ev.reasons),
    }


#: Seconds a new simulation process may take to warm up (a cold numba cache compiles).
READY_TIMEOUT_S = 600.0


def warm_up() -> None:
    """One small simulation of a neutral MF 6.1 tire (the MFeval defaults) through straight
    running and a calibrated step steer: the kernels every simulation uses are compiled."""

    tire = {**MF_DEFAULTS, "FITTYP": 61.0, "FNOMIN": 4000.0, "UNLOADED_RADIUS": 0.3}
    run_simulation(SimulationInput([tire], None, [("straight_running", {}), ("step_steer", {})],
                                   ["sr_drift", "step_yaw_gain"]))  # fmt: skip


def _serve(conn: Connection, parent_pid: int) -> None:
    """A simulation process: warm up, say so, then answer ``SimulationInput`` s on ``conn``
    until it closes."""

    init_simulation_process(parent_pid)
    try:
        warm_up()
        conn.send(("ready", None))
    except Exception as exc:  # the first request reports it
        conn.send(("error", f"warm-up: {describe_exception(exc)}"))
        return
    while True:
        try:
            inp = conn.recv()
        except EOFError:
            return
        try:
            conn.send(("ok", run_simulation(inp)))
        except Exception as exc:  # reported, never a result
            conn.send(("error", describe_exception(exc)))


class _Worker:
    """One simulation process and the parent's end of its pipe."""

    def __init__(self) -> None:
        ctx = mp.get_context("spawn")
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=_serve, args=(child, os.getpid()), daemon=True,
                                name="tireopt-simulation")  # fmt: skip
        self.proc.start()
        child.close()
        self.ready = False

    def wait_ready(self) -> None:
        """Until the process has warmed up (:data:`READY_TIMEOUT_S` at most)."""
        if self.ready:
            return
        if not self.conn.poll(READY_TIMEOUT_S):
            raise SimulationBusyError(f"a simulation process did not start within "
                                      f"{READY_TIMEOUT_S:g} s")  # fmt: skip
        kind, payload = self.conn.recv()
        if kind != "ready":
            raise SimulationFailedError(f"the simulation process could not start: {payload}")
        self.ready = True

    def kill(self) -> None:
        with contextlib.suppress(Exception):
            self.proc.kill()
            self.proc.join(timeout=5)
        with contextlib.suppress(Exception):
            self.conn.close()


class SimulationPool:
    """``workers`` simulation processes, started on first use; :meth:`run` from async code."""

    def __init__(self, workers: int, timeout_s: float) -> None:
        if workers < 1:
            raise ValueError(f"workers: must be >= 1 (got {workers})")
        self.timeout_s = timeout_s
        self._size = workers
        self._idle: list[_Worker] = []
        self._started = 0
        self._lock = threading.Lock()
        self._free = threading.Semaphore(workers)
        self._closed = False

    def _take(self) -> _Worker:
        if not self._free.acquire(timeout=self.timeout_s):
            raise SimulationBusyError(
                f"all {self._size} simulation processes stayed busy for {self.timeout_s:g} s"
            )
        with self._lock:
            if self._idle:
                return self._idle.pop()
            self._started += 1
        try:
            return _Worker()
        except BaseException:
            self._free.release()
            raise

    def _give_back(self, worker: _Worker | None) -> None:
        with self._lock:
            if worker is not None and not self._closed:
                self._idle.append(worker)
            elif worker is not None:
                worker.kill()
        self._free.release()

    def run_blocking(self, inp: SimulationInput) -> dict:
        """Simulate ``inp`` in a pool process: :class:`SimulationTimeoutError` after
        ``timeout_s`` (the process is killed and replaced), :class:`SimulationFailedError` if
        it died or raised, :class:`SimulationBusyError` if no process became free."""
        worker = self._take()
        try:
            try:
                worker.wait_ready()
            except (SimulationBusyError, SimulationFailedError, EOFError, OSError) as exc:
                worker.kill()
                worker = None
                if isinstance(exc, SimulationBusyError | SimulationFailedError):
                    raise
                raise SimulationFailedError("the simulation process died while starting") from None
            worker.conn.send(inp)
            if not worker.conn.poll(self.timeout_s):
                worker.kill()
                worker = None
                raise SimulationTimeoutError(
                    f"the simulation did not finish within {self.timeout_s:g} s (stopped)"
                )
            try:
                kind, payload = worker.conn.recv()
            except (EOFError, OSError):
                code = worker.proc.exitcode
                worker.kill()
                worker = None
                raise SimulationFailedError(
                    f"the simulation process died (exit code {code}: killed or out of memory)"
                ) from None
        except (BrokenPipeError, ConnectionError):
            worker.kill()
            worker = None
            raise SimulationFailedError("the simulation process was gone; retry") from None
        finally:
            self._give_back(worker)
        if kind == "error":
            raise SimulationFailedError(f"the simulation failed: {payload}")
        return payload

    async def run(self, inp: SimulationInput) -> dict:
        """:meth:`run_blocking` on a thread (the event loop keeps serving)."""
        return await asyncio.to_thread(self.run_blocking, inp)

    def close(self) -> None:
        with self._lock:
            self._closed = True
            idle, self._idle = self._idle, []
        for w in idle:
            w.kill()

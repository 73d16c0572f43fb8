"""A real ``tireopt serve`` in a subprocess for the end-to-end API tests.

:class:`ServeProcess` runs ``tireopt serve --host 127.0.0.1 --port P --workers 2`` on its own
SQLite file, waits for ``/readyz``, and can be SIGKILLed and restarted on the same database
(the crash/resume test). API keys are made the way an operator makes them: by running
``tireopt keys create --user NAME`` with the same environment.

The server runs in its own session (process group), so :meth:`ServeProcess.kill` can first
SIGKILL the serve process alone (the crash) and then sweep up the process-pool workers and
the resource tracker it leaves behind, which would otherwise keep computing as orphans.
Every wait is bounded; every started server is killed at teardown and, as a last resort,
at interpreter exit.
"""

from __future__ import annotations

import atexit
import contextlib
import json
import os
import signal
import socket
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import httpx

from tests.paths import MF61_TIR, REPO_ROOT

#: The ``tireopt`` console script of the interpreter running the tests.
_SCRIPT = Path(sys.executable).with_name("tireopt")
TIREOPT = [str(_SCRIPT)] if _SCRIPT.exists() else [sys.executable, "-m", "cli.main"]

#: Seconds to wait for ``/readyz`` after starting the process.
READY_TIMEOUT_S = 60.0
#: Per-request timeout of the test clients (connect, read, write, pool).
REQUEST_TIMEOUT_S = 30.0

_LIVE: set[ServeProcess] = set()


def free_port() -> int:
    """A currently free TCP port on the loopback interface."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class ServerError(RuntimeError):
    """The server did not come up (the message carries the end of its log)."""


class ServeProcess:
    """One ``tireopt serve`` process on ``db_path``, logging to ``log_path``.

    Parameters
    ----------
    directory:
        Holds ``tireopt.db`` and ``serve.log``.
    workers:
        ``--workers`` of the local process pool.
    coordinator:
        False: ``--no-coordinator`` (API only; queued jobs stay QUEUED).
    db_path:
        The SQLite file elsewhere than ``directory`` (e.g. on a small file system).
    """

    def __init__(
        self, directory: Path, *, workers: int = 2, coordinator: bool = True,
        db_path: Path | None = None,
    ) -> None:  # fmt: skip
        directory.mkdir(parents=True, exist_ok=True)
        self.db_path = db_path or directory / "tireopt.db"
        self.log_path = directory / "serve.log"
        self.workers = workers
        self.coordinator = coordinator
        self.port: int | None = None
        self.proc: subprocess.Popen | None = None
        env = {k: v for k, v in os.environ.items() if not k.startswith("TIREOPT_")}
        if "TIREOPT_SIMULATION_NICENESS" in os.environ:  # make test's priority (Makefile)
            env["TIREOPT_SIMULATION_NICENESS"] = os.environ["TIREOPT_SIMULATION_NICENESS"]
        env["TIREOPT_DATABASE_URL"] = f"sqlite:///{self.db_path}"
        env["PYTHONUNBUFFERED"] = "1"
        self.env = env

    # ------------------------------------------------------------------ life cycle
    @property
    def url(self) -> str:
        assert self.port is not None, "server not started"
        return f"http://127.0.0.1:{self.port}"

    def start(self, timeout_s: float = READY_TIMEOUT_S) -> ServeProcess:
        """Start (or, after :meth:`kill`, restart on the same port and database); wait ready."""
        assert self.proc is None, "already running"
        if self.port is None:
            self.port = free_port()
        try:
            self._spawn_and_wait(timeout_s)
        except ServerError:
            if "address already in use" not in self.log_tail().lower():
                raise
            self.port = free_port()  # the old port was taken meanwhile
            self._spawn_and_wait(timeout_s)
        return self

    def _spawn_and_wait(self, timeout_s: float) -> None:
        cmd = [*TIREOPT, "serve", "--host", "127.0.0.1", "--port", str(self.port)]
        cmd += ["--workers", str(self.workers)]
        if not self.coordinator:
            cmd.append("--no-coordinator")
        with self.log_path.open("ab") as log:
            log.write(f"\n===== {' '.join(cmd)}\n".encode())
            log.flush()
            self.proc = subprocess.Popen(
                cmd, cwd=REPO_ROOT, env=self.env, stdin=subprocess.DEVNULL, stdout=log,
                stderr=subprocess.STDOUT, start_new_session=True,
            )  # fmt: skip
        _LIVE.add(self)
        deadline = time.monotonic() + timeout_s
        while True:
            if self.proc.poll() is not None:
                self._reap()
                raise ServerError(f"tireopt serve exited at start-up:\n{self.log_tail()}")
            try:
                r = httpx.get(f"{self.url}/readyz", timeout=2.0)
                if r.status_code == 200:
                    return
            except httpx.HTTPError:
                pass
            if time.monotonic() > deadline:
                self.kill()
                raise ServerError(f"/readyz not ready after {timeout_s:g} s:\n{self.log_tail()}")
            time.sleep(0.1)

    def kill(self) -> None:
        """SIGKILL the serve process (a crash), then the workers it leaves behind."""
        if self.proc is not None:
            self._reap()

    def _reap(self) -> None:
        proc = self.proc
        assert proc is not None
        if proc.returncode is None:  # not reaped yet: its pid (= the group id) stays reserved
            with contextlib.suppress(ProcessLookupError):
                os.kill(proc.pid, signal.SIGKILL)
            deadline = time.monotonic() + 10
            with contextlib.suppress(ChildProcessError):  # until dead (but not reaped)
                while os.waitid(os.P_PID, proc.pid, os.WEXITED | os.WNOWAIT | os.WNOHANG) is None:
                    if time.monotonic() > deadline:
                        break
                    time.sleep(0.01)
        # the pool workers and the resource tracker share the session's process group
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
        self.proc = None
        _LIVE.discard(self)

    def restart(self, timeout_s: float = READY_TIMEOUT_S) -> ServeProcess:
        """:meth:`kill` and start again on the same database (same port if still free)."""
        self.kill()
        return self.start(timeout_s)

    @property
    def running(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def log_tail(self, n: int = 40) -> str:
        try:
            lines = self.log_path.read_text(encoding="utf-8", errors="replace").splitlines()
        except OSError:
            return ""
        return "\n".join(lines[-n:])

    # ------------------------------------------------------------------ helpers
    def create_keys(self, *users: str, timeout_s: float = 60.0) -> dict[str, str]:
        """``{user: key}`` from ``tireopt keys create --user USER`` (run in parallel)."""
        cmd = [*TIREOPT, "keys", "create", "--user"]
        pipes = {"stdin": subprocess.DEVNULL, "stdout": subprocess.PIPE, "stderr": subprocess.PIPE}
        procs = {
            u: subprocess.Popen([*cmd, u], cwd=REPO_ROOT, env=self.env, text=True, **pipes)
            for u in users
        }
        keys = {}
        try:
            for u, p in procs.items():
                out, err = p.communicate(timeout=timeout_s)
                if p.returncode != 0:
                    raise ServerError(f"tireopt keys create --user {u}: exit {p.returncode}\n{err}")
                keys[u] = out.strip().splitlines()[-1]
        finally:
            for p in procs.values():
                if p.poll() is None:
                    p.kill()
                    p.wait(timeout=10)
        return keys

    def client(self, key: str | None = None) -> httpx.Client:
        """An ``httpx.Client`` on this server, authenticated with ``key`` if given."""
        headers = {"Authorization": f"Bearer {key}"} if key is not None else {}
        return httpx.Client(base_url=self.url, headers=headers, timeout=REQUEST_TIMEOUT_S)

    def row_counts(self, tables: tuple[str, ...] = ()) -> dict[str, int]:
        """Row counts of ``tables`` in the SQLite file, read through a read-only connection."""
        tables = tables or ("users", "tires", "jobs", "generations", "individuals", "job_events")
        conn = sqlite3.connect(f"file:{self.db_path}?mode=ro", uri=True, timeout=10)
        try:
            return {t: conn.execute(f"SELECT count(*) FROM {t}").fetchone()[0] for t in tables}
        finally:
            conn.close()

    def query(self, sql: str, params: tuple = ()) -> list[tuple]:
        """Rows of a read-only SQL query on the server's SQLite file."""
        conn = sqlite3.connect(f"file:{self.db_path}?mode=ro", uri=True, timeout=10)
        try:
            return conn.execute(sql, params).fetchall()
        finally:
            conn.close()


# ---------------------------------------------------------------------- client-side helpers
#: Job states after which nothing changes any more.
TERMINAL = frozenset({"COMPLETED", "FAILED", "CANCELLED"})


def small_spec(
    base_tire_id: str, *, generations: int = 4, seed: int = 1, name: str = "e2e small"
) -> dict:
    """The small job: 3 CVs, ramp + step steer, targets = the MF 6.1 sample tire's OMC."""
    return {
        "name": name,
        "base_tire": {"tire_id": base_tire_id},
        "maneuvers": [{"name": "ramp_steer"}, {"name": "step_steer"}],
        "targets_from_tire": {"tire": {"tir": MF61_TIR.read_text()}},
        "design_variables": [{"cv": "ky_nom"}, {"cv": "mu_y_nom"}, {"cv": "alpha_peak_norm"}],
        "optimizer": {
            "strategy": "ga",
            "settings": {"pop0": 12, "pop_min": 8, "max_generations": generations},
        },
        "seed": seed,
    }


def submit(client: httpx.Client, spec: dict) -> str:
    """``POST /v1/jobs``; the new job's id (asserts 201)."""
    r = client.post("/v1/jobs", json=spec)
    assert r.status_code == 201, r.text
    return r.json()["id"]


def wait_for_job(
    client: httpx.Client, job_id: str, timeout_s: float = 120.0, until=TERMINAL
) -> dict:
    """Poll ``GET /v1/jobs/{id}`` until its status is in ``until``; the job JSON."""
    deadline = time.monotonic() + timeout_s
    while True:
        r = client.get(f"/v1/jobs/{job_id}")
        assert r.status_code == 200, r.text
        job = r.json()
        if job["status"] in until:
            return job
        if time.monotonic() > deadline:
            raise TimeoutError(f"job {job_id} still {job['status']} after {timeout_s:g} s")
        time.sleep(0.1)


def generations(client: httpx.Client, job_id: str) -> list[dict]:
    r = client.get(f"/v1/jobs/{job_id}/generations")
    assert r.status_code == 200, r.text
    return r.json()


def individuals(client: httpx.Client, job_id: str, page: int = 5) -> list[dict]:
    """Every individual of every generation, read in pages of ``page`` (paging exercised)."""
    out = []
    for g in generations(client, job_id):
        offset = 0
        while True:
            r = client.get(
                f"/v1/jobs/{job_id}/generations/{g['number']}/individuals",
                params={"limit": page, "offset": offset},
            )
            assert r.status_code == 200, r.text
            rows = r.json()
            out += rows
            if len(rows) < page:
                break
            offset += page
    return out


def events(client: httpx.Client, job_id: str, page: int = 50) -> list[dict]:
    """The whole event log via ``GET /v1/jobs/{id}/events?after=`` (cursor paging)."""
    out: list[dict] = []
    while True:
        after = out[-1]["seq"] if out else 0
        r = client.get(f"/v1/jobs/{job_id}/events", params={"after": after, "limit": page})
        assert r.status_code == 200, r.text
        rows = r.json()
        out += rows
        if len(rows) < page:
            return out


def read_sse(
    client: httpx.Client,
    job_id: str,
    *,
    last_event_id: int | None = None,
    params: dict | None = None,
    timeout_s: float = 120.0,
    on_event=None,
) -> list[dict]:
    """Read ``GET /v1/jobs/{id}/stream`` to its end: ``[{id, event, data}]`` (``data`` parsed
    JSON, ``id`` int). ``on_event(event)`` is called as each event arrives. Bounded: each read
    waits at most the client timeout and the whole stream at most ``timeout_s``."""
    headers = {"Accept": "text/event-stream"}
    if last_event_id is not None:
        headers["Last-Event-ID"] = str(last_event_id)
    deadline = time.monotonic() + timeout_s
    out: list[dict] = []
    fields: dict[str, str] = {}
    data: list[str] = []

    def dispatch() -> None:
        if not data and not fields:
            return
        ev = {
            "id": int(fields["id"]) if "id" in fields else None,
            "event": fields.get("event", "message"),
            "data": json.loads("\n".join(data)) if data else None,
        }
        out.append(ev)
        fields.clear()
        data.clear()
        if on_event is not None:
            on_event(ev)

    with client.stream("GET", f"/v1/jobs/{job_id}/stream", headers=headers, params=params) as r:
        assert r.status_code == 200, r.read().decode()
        assert r.headers["content-type"].startswith("text/event-stream"), r.headers
        for line in r.iter_lines():
            if time.monotonic() > deadline:
                raise TimeoutError(f"stream of job {job_id} still open after {timeout_s:g} s")
            if line == "":
                dispatch()
            elif line.startswith(":"):
                continue  # comment / keep-alive
            else:
                name, _, value = line.partition(":")
                value = value.removeprefix(" ")
                if name == "data":
                    data.append(value)
                else:
                    fields[name] = value
        dispatch()
    return out


@atexit.register
def _kill_leftovers() -> None:  # pragma: no cover - only after an interrupted run
    for server in list(_LIVE):
        server.kill()

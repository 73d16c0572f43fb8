"""Subprocesses of the distributed tests: ``tireopt worker`` and ``tireopt coordinator``.

Each process runs in its own session (so its own process group, ``pgid == pid``) with its
output in a log file; :class:`ProcessSet` starts them with one environment and SIGKILLs every
group it started at teardown (and, as a last resort, at interpreter exit). Every wait is
bounded.

A Celery worker (``-P prefork``) is one main process plus its pool children: the children
evaluate the batches and the lease owner of the rows a child claimed is
``celery-<host>-<child pid>`` (:func:`worker.tasks.worker_id`), so a test finds the exact
process to kill from the database. ``/proc/<pid>/task/*/children`` needs
``CONFIG_PROC_CHILDREN``; without it the children are found by scanning ``/proc/*/stat``.
"""

from __future__ import annotations

import atexit
import contextlib
import os
import re
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

from tests.paths import REPO_ROOT

#: The console script of the venv running the tests.
TIREOPT = Path(sys.executable).with_name("tireopt")

#: Fast leases and polling for the tests (environment of every process started here).
FAST_SETTINGS = {
    "TIREOPT_LEASE_S": "3",
    "TIREOPT_QUEUE_LEASE_S": "6",
    "TIREOPT_JOB_LEASE_S": "2",
    "TIREOPT_VISIBILITY_TIMEOUT_S": "5",
    "TIREOPT_POLL_S": "0.1",
    "TIREOPT_MAX_ATTEMPTS": "4",
}

#: Seconds a worker gets to log ``ready.`` with its pool up, and a coordinator to start.
START_TIMEOUT_S = 60.0
#: Seconds to wait for a SIGKILLed process group to be reaped.
KILL_TIMEOUT_S = 10.0

_STORED = re.compile(r"stored (\d+) of (\d+) results")
_LIVE: set[ManagedProcess] = set()


def wait_until(
    predicate: Callable[[], object], timeout_s: float, what: str, interval_s: float = 0.05
):
    """Poll ``predicate`` until it returns something truthy (returned); TimeoutError after."""
    deadline = time.monotonic() + timeout_s
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() > deadline:
            raise TimeoutError(f"{what}: not within {timeout_s:g} s")
        time.sleep(interval_s)


def base_env(**overrides: str) -> dict[str, str]:
    """This process's environment without ``TIREOPT_*`` and thread counts, plus
    :data:`FAST_SETTINGS` and ``overrides`` (unbuffered output). The thread counts are left to
    the processes, as in a deployment: the pool children limit themselves (issue 20)."""
    drop = ("TIREOPT_", "NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS",
            "MKL_NUM_THREADS")  # fmt: skip
    env = {k: v for k, v in os.environ.items() if not k.startswith(drop)}
    env.update(FAST_SETTINGS)
    if "TIREOPT_SIMULATION_NICENESS" in os.environ:  # make test's priority (Makefile)
        env["TIREOPT_SIMULATION_NICENESS"] = os.environ["TIREOPT_SIMULATION_NICENESS"]
    env.update({"PYTHONUNBUFFERED": "1"})
    # the tests read these log lines: human format, INFO
    env.update({"TIREOPT_LOG_FORMAT": "text", "TIREOPT_LOG_LEVEL": "INFO"})
    env.update(overrides)
    return env


def children(pid: int) -> list[int]:
    """Pids of the direct children of ``pid`` (empty if it has none or is gone)."""
    found: set[int] = set()
    tasks = list(Path(f"/proc/{pid}/task").glob("*/children"))
    if tasks:
        for f in tasks:
            with contextlib.suppress(OSError, ValueError):
                found.update(int(x) for x in f.read_text().split())
        return sorted(found)
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            text = stat.read_text()
        except OSError:  # exited meanwhile
            continue
        # pid (comm) state ppid ...; comm may contain spaces and parentheses
        fields = text[text.rindex(")") + 2 :].split()
        if len(fields) > 1 and int(fields[1]) == pid:
            found.add(int(stat.parent.name))
    return sorted(found)


def alive(pid: int) -> bool:
    """``pid`` exists and is not a zombie."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return text[text.rindex(")") + 2 :].split()[0] != "Z"


def owner_pid(lease_owner: str) -> int:
    """The pool child pid in a worker's lease owner ``celery-<host>-<pid>``."""
    return int(lease_owner.rsplit("-", 1)[1])


class ManagedProcess:
    """One ``tireopt`` subprocess in its own process group, output in ``log_path``."""

    def __init__(self, name: str, args: list[str], env: dict[str, str], log_dir: Path) -> None:
        self.name = name
        self.args = args
        self.log_path = log_dir / f"{name}.log"
        with self.log_path.open("ab") as log:
            self.popen = subprocess.Popen(
                [str(TIREOPT), *args], cwd=REPO_ROOT, env=env, stdin=subprocess.DEVNULL,
                stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
            )  # fmt: skip
        _LIVE.add(self)

    @property
    def pid(self) -> int:
        return self.popen.pid

    @property
    def running(self) -> bool:
        return self.popen.poll() is None

    def log(self) -> str:
        try:
            return self.log_path.read_text(encoding="utf-8", errors="replace")
        except OSError:
            return ""

    def log_tail(self, n: int = 40) -> str:
        return "\n".join(self.log().splitlines()[-n:])

    def wait_for_log(self, pattern: str, timeout_s: float, count: int = 1) -> None:
        """Wait until ``pattern`` (a regex) matched ``count`` times; fail early on exit."""

        def seen() -> bool:
            if len(re.findall(pattern, self.log())) >= count:
                return True
            if not self.running:
                raise RuntimeError(
                    f"{self.name} exited ({self.popen.returncode}) before logging "
                    f"{pattern!r}:\n{self.log_tail()}"
                )
            return False

        wait_until(seen, timeout_s, f"{self.name} logging {pattern!r}")

    def kill_group(self) -> None:
        """SIGKILL the whole process group (the process and all its children) and reap it."""
        with contextlib.suppress(ProcessLookupError):
            os.killpg(self.pid, signal.SIGKILL)
        try:
            self.popen.wait(timeout=KILL_TIMEOUT_S)
        except subprocess.TimeoutExpired as exc:  # pragma: no cover - unkillable
            raise RuntimeError(f"{self.name} pid {self.pid} survived SIGKILL") from exc
        with contextlib.suppress(Exception):
            wait_until(lambda: not _group_alive(self.pid), KILL_TIMEOUT_S, "group exit")
        _LIVE.discard(self)


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # pragma: no cover
        return True
    # members may be zombies of an exited parent, reaped by init shortly
    for stat in Path("/proc").glob("[0-9]*/stat"):
        with contextlib.suppress(OSError, ValueError, IndexError):
            text = stat.read_text()
            fields = text[text.rindex(")") + 2 :].split()
            if int(fields[3]) == pgid and fields[0] != "Z":
                return True
    return False


class WorkerProcess(ManagedProcess):
    """``tireopt worker -c N --name NAME``: a Celery main process and its pool children."""

    def __init__(self, name: str, concurrency: int, env: dict[str, str], log_dir: Path) -> None:
        super().__init__(
            name, ["worker", "-c", str(concurrency), "--name", f"{name}@%h"], env, log_dir
        )
        self.concurrency = concurrency

    def pool_children(self) -> list[int]:
        """Pids of the live pool processes."""
        return [p for p in children(self.pid) if alive(p)]

    def wait_ready(self, timeout_s: float = START_TIMEOUT_S) -> WorkerProcess:
        """Until the worker logged ``ready.`` and all its pool processes exist."""
        self.wait_for_log(r"@\S+ ready\.", timeout_s)
        wait_until(
            lambda: len(self.pool_children()) >= self.concurrency, timeout_s, f"{self.name} pool"
        )
        return self

    def stored(self) -> list[int]:
        """``N`` of every ``stored N of M results`` line (one per batch that claimed rows)."""
        return [int(m.group(1)) for m in _STORED.finditer(self.log())]

    def kill_child(self, pid: int) -> None:
        """SIGKILL one pool process (the main process forks a replacement)."""
        assert pid in children(self.pid), f"{pid} is not a pool process of {self.name}"
        os.kill(pid, signal.SIGKILL)


class ProcessSet:
    """The subprocesses of one test, all sharing ``env``; :meth:`close` kills them all."""

    def __init__(self, env: dict[str, str], log_dir: Path) -> None:
        self.env = env
        self.log_dir = log_dir
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self.procs: list[ManagedProcess] = []
        self._workers = 0
        self._coordinators = 0

    def worker(self, concurrency: int = 1, *, wait: bool = True, **env: str) -> WorkerProcess:
        """Start ``tireopt worker -c concurrency`` (extra environment ``env``)."""
        self._workers += 1
        w = WorkerProcess(f"w{self._workers}", concurrency, {**self.env, **env}, self.log_dir)
        self.procs.append(w)
        return w.wait_ready() if wait else w

    def workers(self, n: int, concurrency: int = 1, **env: str) -> list[WorkerProcess]:
        """Start ``n`` workers at once, then wait until all are ready."""
        started = [self.worker(concurrency, wait=False, **env) for _ in range(n)]
        return [w.wait_ready() for w in started]

    def coordinator(self, **env: str) -> ManagedProcess:
        """Start ``tireopt coordinator`` (the Celery executor unless ``env`` says otherwise)."""
        self._coordinators += 1
        c = ManagedProcess(
            f"coordinator{self._coordinators}", ["coordinator"],
            {**self.env, "TIREOPT_EXECUTOR": "celery", **env}, self.log_dir,
        )  # fmt: skip
        self.procs.append(c)
        return c

    def logs(self, n: int = 60) -> str:
        return "\n".join(f"===== {p.name} ({p.log_path})\n{p.log_tail(n)}" for p in self.procs)

    def close(self) -> None:
        for p in self.procs:
            p.kill_group()


def publish_batch(
    broker_url: str, queue: str, job_id: str, generation: int, ids: list[int], task_id: str
) -> None:
    """Publish ``tireopt.evaluate_batch(job_id, generation, ids)`` as the coordinator does,
    from a throw-away Celery app (the test process's own settings are left alone)."""
    from celery import Celery

    app = Celery("tireopt-test", broker=broker_url)
    app.conf.update(task_serializer="json", accept_content=["json"], task_ignore_result=True)
    try:
        app.send_task(
            "tireopt.evaluate_batch", args=[job_id, generation, list(ids)], task_id=task_id,
            queue=queue,
        )  # fmt: skip
    finally:
        app.close()


@atexit.register
def _kill_all() -> None:
    """Last resort: no test process outlives the test run."""
    for p in list(_LIVE):
        with contextlib.suppress(Exception):
            p.kill_group()

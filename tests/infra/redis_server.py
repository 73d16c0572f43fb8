"""A real, throw-away ``redis-server`` in a subprocess for the tests.

:class:`RedisServer` starts ``/usr/bin/redis-server`` (installed by
``scripts/ensure_services.sh``) on a free loopback port, without persistence
(``--save "" --appendonly no``) and with ``--maxmemory-policy noeviction`` (what a Celery
broker needs: a full Redis must refuse writes, not silently drop queued tasks). It waits
until the server answers ``PING``; :meth:`RedisServer.kill` (SIGKILL) and
:meth:`RedisServer.restart` (same port, so the same :attr:`RedisServer.url`) let tests
simulate a broker outage. Since nothing is persisted, a restarted server is empty.

Every wait is bounded; the server runs in its own session (a Ctrl-C of the test run does not
hit it mid-test) and is stopped at teardown and, as a last resort, at interpreter exit.
"""

from __future__ import annotations

import atexit
import contextlib
import shutil
import signal
import socket
import subprocess
import tempfile
import time
from pathlib import Path

#: The Debian package's binary (``apt-get install redis-server``).
REDIS_SERVER = Path("/usr/bin/redis-server")
#: Seconds to wait for ``PING`` after starting the process.
START_TIMEOUT_S = 15.0
#: Seconds to wait for the process to exit after SIGTERM before it is SIGKILLed.
STOP_TIMEOUT_S = 10.0

_LIVE: set[RedisServer] = set()


def free_port() -> int:
    """A currently free TCP port on the loopback interface."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class ServiceError(RuntimeError):
    """A test service is missing or did not come up (the message says why)."""


class RedisServer:
    """One ``redis-server`` process on ``127.0.0.1:<port>``, database 0.

    Parameters
    ----------
    binary:
        The ``redis-server`` executable.
    directory:
        Working directory (``--dir``) and log file location; a fresh temporary directory,
        removed by :meth:`close`, if not given.
    """

    def __init__(self, binary: Path = REDIS_SERVER, directory: Path | None = None) -> None:
        if not (binary.is_file() and binary.stat().st_mode & 0o111):
            raise ServiceError(
                f"{binary} not found: run `bash scripts/ensure_services.sh` (as root) or "
                "`apt-get install -y redis-server`"
            )
        self.binary = binary
        self._own_dir = directory is None
        self.directory = (
            Path(tempfile.mkdtemp(prefix="tireopt-redis-")) if directory is None else directory
        )
        self.directory.mkdir(parents=True, exist_ok=True)
        self.log_path = self.directory / "redis.log"
        self.port: int | None = None
        self.proc: subprocess.Popen | None = None

    # ------------------------------------------------------------------ life cycle
    @property
    def url(self) -> str:
        """``redis://127.0.0.1:<port>/0`` (stable across :meth:`restart`)."""
        if self.port is None:
            raise ServiceError("Redis server not started")
        return f"redis://127.0.0.1:{self.port}/0"

    @property
    def running(self) -> bool:
        """The process is alive (it may not answer yet)."""
        return self.proc is not None and self.proc.poll() is None

    def start(self, timeout_s: float = START_TIMEOUT_S) -> RedisServer:
        """Start on a free port (or, after :meth:`stop`/:meth:`kill`, on the same port).

        Returns once the server answers ``PING``; raises :class:`ServiceError` (with the end
        of the log) if it exits or does not answer within ``timeout_s``.
        """
        if self.running:
            raise ServiceError("Redis server already running")
        keep_port = self.port is not None
        if self.port is None:
            self.port = free_port()
        try:
            self._spawn_and_wait(timeout_s)
        except ServiceError:
            # The free port was taken between probing and binding: retry on another one,
            # but only for a first start (a restart must keep the URL).
            if keep_port or "address already in use" not in self.log_tail().lower():
                raise
            self.port = free_port()
            self._spawn_and_wait(timeout_s)
        return self

    def _spawn_and_wait(self, timeout_s: float) -> None:
        cmd = [
            str(self.binary),
            "--save", "",
            "--appendonly", "no",
            "--maxmemory-policy", "noeviction",
            "--bind", "127.0.0.1",
            "--port", str(self.port),
            "--dir", str(self.directory),
            "--daemonize", "no",
        ]  # fmt: skip
        with self.log_path.open("ab") as log:
            log.write(f"\n===== {' '.join(cmd)}\n".encode())
            log.flush()
            self.proc = subprocess.Popen(
                cmd, cwd=self.directory, stdin=subprocess.DEVNULL, stdout=log,
                stderr=subprocess.STDOUT, start_new_session=True,
            )  # fmt: skip
        _LIVE.add(self)
        deadline = time.monotonic() + timeout_s
        while not self.ping():
            if self.proc.poll() is not None:
                self._reap()
                raise ServiceError(f"redis-server exited at start-up:\n{self.log_tail()}")
            if time.monotonic() > deadline:
                self.kill()
                raise ServiceError(
                    f"redis-server did not answer PING within {timeout_s:g} s:\n{self.log_tail()}"
                )
            time.sleep(0.05)

    def ping(self, timeout_s: float = 1.0) -> bool:
        """The server answers ``PING`` within ``timeout_s`` (one try: no client retries)."""
        import redis
        from redis.backoff import NoBackoff
        from redis.retry import Retry

        if self.port is None:
            return False
        client = redis.Redis(
            host="127.0.0.1", port=self.port, socket_timeout=timeout_s,
            socket_connect_timeout=timeout_s, retry=Retry(NoBackoff(), 0),
        )  # fmt: skip
        try:
            return bool(client.ping())
        except (redis.ConnectionError, redis.TimeoutError, redis.ResponseError):
            return False  # refused, or "LOADING" while starting up
        finally:
            client.close()

    def stop(self, timeout_s: float = STOP_TIMEOUT_S) -> None:
        """SIGTERM (a clean shutdown; nothing is saved), SIGKILL after ``timeout_s``."""
        if self.proc is not None:
            if self.proc.poll() is None:
                with contextlib.suppress(ProcessLookupError):
                    self.proc.send_signal(signal.SIGTERM)
                with contextlib.suppress(subprocess.TimeoutExpired):  # then SIGKILL
                    self.proc.wait(timeout=timeout_s)
            self._reap()

    def kill(self) -> None:
        """SIGKILL the server (a crash); :meth:`restart` brings it back on the same port.

        A test that kills the session's server must restart it (e.g. in ``finally``),
        or the tests after it find no broker.
        """
        if self.proc is not None:
            self._reap()

    def restart(self, timeout_s: float = START_TIMEOUT_S) -> RedisServer:
        """Stop (if running) and start again on the same port; waits for ``PING``.

        The new server is empty: without persistence nothing survives.
        """
        self.stop()
        return self.start(timeout_s)

    def close(self) -> None:
        """:meth:`stop` and remove the temporary directory (if this object made it)."""
        self.stop()
        _LIVE.discard(self)
        if self._own_dir:
            shutil.rmtree(self.directory, ignore_errors=True)

    def _reap(self) -> None:
        proc = self.proc
        assert proc is not None
        if proc.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                proc.kill()
        try:
            proc.wait(timeout=STOP_TIMEOUT_S)
        except subprocess.TimeoutExpired as exc:  # pragma: no cover - a zombie we cannot reap
            raise ServiceError(f"redis-server pid {proc.pid} did not die after SIGKILL") from exc
        self.proc = None

    def log_tail(self, n: int = 30) -> str:
        """The last ``n`` lines of the server log."""
        try:
            lines = self.log_path.read_text(encoding="utf-8", errors="replace").splitlines()
        except OSError:
            return ""
        return "\n".join(lines[-n:])

    def __enter__(self) -> RedisServer:
        return self.start() if not self.running else self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


@atexit.register
def _close_all() -> None:
    """Last resort: no ``redis-server`` outlives the test process."""
    for server in list(_LIVE):
        with contextlib.suppress(Exception):
            server.close()

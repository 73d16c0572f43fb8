"""A real, throw-away PostgreSQL cluster for the tests.

:class:`PostgresServer` runs ``initdb`` on a fresh temporary directory and ``pg_ctl start`` on
a free loopback port (binaries of the highest ``/usr/lib/postgresql/<version>/bin``,
installed by ``scripts/ensure_services.sh``). Durability is off (``fsync``,
``synchronous_commit``, ``full_page_writes``): the data is thrown away anyway. Clients
connect over TCP as the superuser ``postgres`` without a password (``initdb -A trust``);
:meth:`PostgresServer.create_database` makes one database per test.

PostgreSQL refuses to run as root, so when the tests run as root (CI) ``initdb`` and
``pg_ctl`` run as the ``postgres`` OS user (``runuser -u postgres --``, the Debian package
creates that user) on a directory it owns, inside a world-traversable temporary directory.
Every wait is bounded; the cluster is stopped and removed at teardown and, as a last resort,
at interpreter exit.
"""

from __future__ import annotations

import atexit
import contextlib
import os
import pwd
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

from tests.infra.redis_server import ServiceError, free_port

#: Where the Debian packages put the server binaries (one directory per major version).
POSTGRES_LIB = Path("/usr/lib/postgresql")
#: The OS user the server runs as when the tests run as root.
POSTGRES_OS_USER = "postgres"
#: The database superuser (``initdb -U``).
SUPERUSER = "postgres"
#: Seconds for ``initdb`` and for ``pg_ctl start``/``stop`` to finish.
INITDB_TIMEOUT_S = 120.0
START_TIMEOUT_S = 60
STOP_TIMEOUT_S = 30

_LIVE: set[PostgresServer] = set()
_IDENTIFIER = re.compile(r"[a-z_][a-z0-9_]{0,62}")


def find_bindir(root: Path = POSTGRES_LIB) -> Path:
    """``<root>/<highest version>/bin`` holding ``initdb``, ``pg_ctl`` and ``postgres``."""

    def version(p: Path) -> tuple[int, ...]:
        return tuple(int(x) for x in re.findall(r"\d+", p.name)) or (0,)

    candidates = sorted(
        (d / "bin" for d in root.glob("*") if d.name[:1].isdigit()),
        key=lambda b: version(b.parent),
        reverse=True,
    )
    for bindir in candidates:
        if all(os.access(bindir / name, os.X_OK) for name in ("initdb", "pg_ctl", "postgres")):
            return bindir
    raise ServiceError(
        f"no PostgreSQL server binaries (initdb, pg_ctl, postgres) in {root}/*/bin: run "
        "`bash scripts/ensure_services.sh` (as root) or `apt-get install -y postgresql`"
    )


def _traversable_by_others(path: Path) -> bool:
    """Every directory from ``/`` to ``path`` lets other users pass (``o+x``)."""
    return all(p.stat().st_mode & 0o001 for p in (path, *path.parents))


class PostgresServer:
    """One PostgreSQL cluster on ``127.0.0.1:<port>`` (call :meth:`start`).

    Parameters
    ----------
    bindir:
        Directory of ``initdb``/``pg_ctl``/``postgres``; default :func:`find_bindir`.
    """

    def __init__(self, bindir: Path | None = None) -> None:
        self.bindir = find_bindir() if bindir is None else bindir
        self.as_root = os.geteuid() == 0
        if self.as_root:
            try:
                self._os_user = pwd.getpwnam(POSTGRES_OS_USER)
            except KeyError as exc:
                raise ServiceError(
                    f"running as root but there is no {POSTGRES_OS_USER!r} OS user to run "
                    "PostgreSQL as (the Debian postgresql package creates it)"
                ) from exc
            if shutil.which("runuser") is None:
                raise ServiceError("running as root but `runuser` (util-linux) is missing")
        tmp = Path(tempfile.gettempdir()).resolve()
        if self.as_root and not _traversable_by_others(tmp):
            tmp = Path("/tmp")
        self.base = Path(tempfile.mkdtemp(prefix="tireopt-pg-", dir=tmp))
        self.data_dir = self.base / "data"
        self.socket_dir = self.base / "socket"
        self.log_path = self.base / "postgres.log"
        self.port: int | None = None
        self._started = False

    # ------------------------------------------------------------------ commands
    def _run(self, args: list[str], timeout_s: float) -> subprocess.CompletedProcess:
        """Run a PostgreSQL binary (as the ``postgres`` OS user when we are root)."""
        cmd = [str(self.bindir / args[0]), *args[1:]]
        if self.as_root:
            cmd = ["runuser", "-u", POSTGRES_OS_USER, "--", *cmd]
        env = {k: v for k, v in os.environ.items() if not k.startswith("PG")}
        env["LC_ALL"] = "C"
        try:
            return subprocess.run(
                cmd, cwd=self.base, env=env, stdin=subprocess.DEVNULL, capture_output=True,
                text=True, timeout=timeout_s, check=False,
            )  # fmt: skip
        except subprocess.TimeoutExpired as exc:
            raise ServiceError(f"{' '.join(cmd)} did not finish within {timeout_s:g} s") from exc

    def _check(self, proc: subprocess.CompletedProcess, what: str) -> None:
        if proc.returncode != 0:
            raise ServiceError(
                f"{what} failed (exit {proc.returncode}):\n{proc.stdout}\n{proc.stderr}\n"
                f"{self.log_tail()}"
            )

    # ------------------------------------------------------------------ life cycle
    def start(self) -> PostgresServer:
        """``initdb`` (first time) and ``pg_ctl start -w`` on a free port; returns when ready."""
        if self._started:
            raise ServiceError("PostgreSQL server already running")
        _LIVE.add(self)
        if not self.data_dir.exists():
            self._initdb()
        for attempt in range(3):
            self.port = free_port()
            proc = self._pg_ctl_start()
            if proc.returncode == 0:
                break
            # The free port was taken between probing and binding: try another one.
            if attempt == 2 or "already in use" not in self.log_tail().lower():
                self._check(proc, "pg_ctl start")
        self._started = True
        self._wait_connectable()
        return self

    def _initdb(self) -> None:
        self.base.chmod(0o755)
        self.data_dir.mkdir(mode=0o700)
        self.socket_dir.mkdir(mode=0o755)
        self.log_path.touch()
        if self.as_root:
            for p in (self.data_dir, self.socket_dir, self.log_path):
                os.chown(p, self._os_user.pw_uid, self._os_user.pw_gid)
        args = ["initdb", "-D", str(self.data_dir), "-A", "trust", "-U", SUPERUSER]
        args += ["--encoding", "UTF8", "--locale", "C", "--no-sync"]
        self._check(self._run(args, INITDB_TIMEOUT_S), "initdb")

    def _pg_ctl_start(self) -> subprocess.CompletedProcess:
        options = (
            f"-p {self.port} -k {self.socket_dir} -c listen_addresses=127.0.0.1 "
            "-c fsync=off -c synchronous_commit=off -c full_page_writes=off "
            "-c max_connections=200"
        )
        args = ["pg_ctl", "start", "-D", str(self.data_dir), "-l", str(self.log_path)]
        args += ["-w", "-t", str(START_TIMEOUT_S), "-o", options]
        return self._run(args, START_TIMEOUT_S + 10)

    def _wait_connectable(self) -> None:
        """``pg_ctl -w`` waited for the socket; check that TCP works too."""
        with self.connect():
            pass

    def stop(self) -> None:
        """``pg_ctl stop -m fast`` (``immediate`` if that does not finish in time)."""
        if not self._started:
            return
        args = ["pg_ctl", "stop", "-D", str(self.data_dir), "-w", "-t", str(STOP_TIMEOUT_S)]
        proc = self._run([*args, "-m", "fast"], STOP_TIMEOUT_S + 10)
        if proc.returncode != 0:
            proc = self._run([*args, "-m", "immediate"], STOP_TIMEOUT_S + 10)
        self._started = False
        self._check(proc, "pg_ctl stop")

    def close(self) -> None:
        """:meth:`stop` and remove the cluster's directory."""
        try:
            self.stop()
        finally:
            _LIVE.discard(self)
            shutil.rmtree(self.base, ignore_errors=True)

    @property
    def running(self) -> bool:
        """The cluster was started and not stopped."""
        return self._started

    def log_tail(self, n: int = 30) -> str:
        """The last ``n`` lines of the server log."""
        try:
            lines = self.log_path.read_text(encoding="utf-8", errors="replace").splitlines()
        except OSError:
            return ""
        return "\n".join(lines[-n:])

    def __enter__(self) -> PostgresServer:
        return self.start() if not self._started else self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    # ------------------------------------------------------------------ databases
    def url(self, dbname: str = "postgres") -> str:
        """The SQLAlchemy URL of ``dbname`` (driver psycopg 3)."""
        if self.port is None:
            raise ServiceError("PostgreSQL server not started")
        return f"postgresql+psycopg://{SUPERUSER}@127.0.0.1:{self.port}/{dbname}"

    def dsn(self, dbname: str = "postgres") -> str:
        """The libpq connection string of ``dbname`` (for :func:`psycopg.connect`)."""
        if self.port is None:
            raise ServiceError("PostgreSQL server not started")
        return f"host=127.0.0.1 port={self.port} user={SUPERUSER} dbname={dbname}"

    def connect(self, dbname: str = "postgres"):
        """A psycopg 3 connection in autocommit mode (use it as a context manager)."""
        import psycopg

        return psycopg.connect(self.dsn(dbname), autocommit=True, connect_timeout=10)

    def create_database(self, name: str) -> str:
        """``CREATE DATABASE name`` (empty, from ``template1``); returns its SQLAlchemy URL."""
        from psycopg import sql

        _check_identifier(name)
        with self.connect() as conn:
            conn.execute(sql.SQL("CREATE DATABASE {}").format(sql.Identifier(name)))
        return self.url(name)

    def drop_database(self, name: str) -> None:
        """``DROP DATABASE IF EXISTS name WITH (FORCE)`` (ends its open connections)."""
        from psycopg import sql

        _check_identifier(name)
        with self.connect() as conn:
            conn.execute(
                sql.SQL("DROP DATABASE IF EXISTS {} WITH (FORCE)").format(sql.Identifier(name))
            )


def _check_identifier(name: str) -> None:
    if not _IDENTIFIER.fullmatch(name):
        raise ValueError(f"database name {name!r}: want [a-z_][a-z0-9_]*, at most 63 characters")


@atexit.register
def _close_all() -> None:
    """Last resort: no test cluster outlives the test process."""
    for server in list(_LIVE):
        with contextlib.suppress(Exception):
            server.close()

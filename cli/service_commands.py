"""``tireopt serve | coordinator | optimize | keys create | db upgrade``."""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Annotated

import typer
from pydantic import ValidationError

from cli.errors import fail, guarded
from services.config import Settings, get_settings
from services.logging_config import configure_logging, install_celery_hook

keys_app = typer.Typer(help="API keys.", no_args_is_help=True)
db_app = typer.Typer(help="Database schema.", no_args_is_help=True)


def _settings(database_url: str | None = None, workers: int | None = None) -> Settings:
    s = get_settings()
    update = {}
    if database_url is not None:
        update["database_url"] = database_url
    if workers is not None:
        if workers < 1:
            fail(f"--workers: must be >= 1 (got {workers})")
        update["workers"] = workers
    return s.model_copy(update=update) if update else s


DbOption = Annotated[
    str | None, typer.Option("--database-url", help="Default: $TIREOPT_DATABASE_URL.")
]


@guarded
def serve_command(
    host: Annotated[str, typer.Option(help="Bind address.")] = "127.0.0.1",
    port: Annotated[int, typer.Option(help="Port.")] = 8000,
    database_url: DbOption = None,
    workers: Annotated[int | None, typer.Option(help="Worker processes.")] = None,
    no_coordinator: Annotated[
        bool, typer.Option("--no-coordinator", help="API only (run `tireopt coordinator`).")
    ] = False,
) -> None:
    """Run the API with the embedded coordinator and local executor."""
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    import uvicorn

    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from api.main import create_app

    settings = _settings(database_url, workers)
    configure_logging(settings.log_level, settings.log_format == "json")
    app = create_app(settings, run_coordinator=not no_coordinator)
    # log_config=None: uvicorn's loggers propagate to the root handler configured above
    uvicorn.run(app, host=host, port=port, log_config=None, log_level=settings.log_level.lower())


@guarded
def coordinator_command(
    database_url: DbOption = None,
    workers: Annotated[int | None, typer.Option(help="Worker processes.")] = None,
) -> None:
    """Run the coordinator loop alone (resumes every RUNNING job where it stood)."""
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from services.coordinator import Coordinator
    from services.db.engine import Database
    from services.db.migrate import ensure_schema
    from services.executors import make_executor

    settings = _settings(database_url, workers)
    configure_logging(settings.log_level, settings.log_format == "json")
    ensure_schema(settings.database_url)
    executor = make_executor(settings.executor, settings.workers)
    try:
        Coordinator(Database(settings.database_url), executor, settings).run_forever()
    except KeyboardInterrupt:
        pass
    finally:
        executor.close()


def _inline_tir_files(node, base_dir: Path):
    """Replace ``{"tir_file": path}`` (CLI convenience, relative to the job file) by
    ``{"tir": text}`` anywhere in the spec."""
    if isinstance(node, dict):
        if set(node) == {"tir_file"}:
            p = Path(node["tir_file"])
            p = p if p.is_absolute() else base_dir / p
            try:
                return {"tir": p.read_text(encoding="utf-8", errors="replace")}
            except OSError as exc:
                fail(f"tir_file: cannot read {p}: {exc.strerror}")
        return {k: _inline_tir_files(v, base_dir) for k, v in node.items()}
    if isinstance(node, list):
        return [_inline_tir_files(v, base_dir) for v in node]
    return node


def load_job_file(path: Path) -> dict:
    """A job spec from a JSON file (``tir_file`` references inlined); one-line errors."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        fail(f"{path}: {exc.strerror}")
    except json.JSONDecodeError as exc:
        fail(f"{path}: line {exc.lineno}: invalid JSON: {exc.msg}")
    if not isinstance(data, dict):
        fail(f"{path}: a JSON object is required")
    return _inline_tir_files(data, path.parent)


def _spec_or_fail(data: dict):

    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from services.spec import JobSpec

    try:
        return JobSpec.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = ".".join(str(x) for x in err["loc"]) or "spec"
        fail(f"{loc}: {err['msg']}")


@guarded
def optimize_command(
    job_file: Annotated[Path, typer.Argument(help="Job spec (JSON, as POST /v1/jobs).")],
    out: Annotated[Path, typer.Option("--out", help="Output directory.")],
    database_url: Annotated[
        str | None, typer.Option("--database-url", help="Default: sqlite file in --out.")
    ] = None,
    workers: Annotated[int | None, typer.Option(help="Worker processes.")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", help="No progress bar.")] = False,
) -> None:
    """Run a job without a server; writes DIR/result.json and DIR/result.tir."""
    spec = _spec_or_fail(load_job_file(job_file))
    run = run_spec_locally(spec, out, database_url, workers, quiet)
    _print_table(run_console(), run.result)
    print(f"result: {out / 'result.json'}  tire: {out / 'result.tir'}  "
          f"plot: {out / 'convergence.png'}")  # fmt: skip


def run_console():
    """The console progress and tables go to (stderr: stdout stays for results)."""
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from rich.console import Console

    return Console(stderr=True)


def run_spec_locally(spec, out: Path, database_url: str | None, workers: int | None, quiet: bool):
    """Run ``spec`` to its end (:mod:`services.local_run`) with a progress bar;
    write ``result.json``, ``result.tir`` (a per-axle design: the front tire, and
    ``result_front.tir``, ``result_rear.tir``) and ``convergence.png`` to ``out``; exit ≠ 0
    with a one-line message unless the job COMPLETED."""
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from services.convergence_plot import write_convergence_plot
    from services.local_run import create_local_job, run_local_job
    from services.results import result_axles, result_tir_text
    from services.states import JobStatus

    out.mkdir(parents=True, exist_ok=True)
    url = database_url or f"sqlite:///{(out / 'tireopt.db').resolve()}"
    settings = _settings(url, workers)
    db, job_id = create_local_job(spec, settings)  # a SpecError: `guarded`'s one line
    total = int(spec.optimizer.settings.get("max_generations", 100))
    total += spec.optimizer.surrogate is not None  # generation 0 is the meta-model's DoE
    progress = Progress(
        TextColumn("gen {task.completed:>3}/{task.total}"), BarColumn(),
        TextColumn("best Err {task.fields[best]:>9} %"), TimeElapsedColumn(),
        console=run_console(), disable=quiet,
    )  # fmt: skip
    task = progress.add_task("optimize", total=total, best="-")

    def on_generation(_job: str, g: dict) -> None:
        best = g.get("best_so_far")
        progress.update(task, completed=g["generation"] + 1,
                        best=f"{best:.4g}" if best is not None else "-")  # fmt: skip

    def on_failure(_job: str, f: dict) -> None:  # at once, not after a lease expiry
        then = "retrying" if f["retry"] else "no attempts left"
        progress.console.print(f"batch of generation {f['generation']} failed ({then}): "
                               f"{f['error']}", markup=False, highlight=False,
                               soft_wrap=True)  # fmt: skip

    # the coordinator's warnings would reach stderr through logging's last-resort handler
    # a second time: on_failure and the final message say it here
    quiet_log = logging.getLogger("tireopt.coordinator")
    if not any(isinstance(h, logging.NullHandler) for h in quiet_log.handlers):
        quiet_log.addHandler(logging.NullHandler())
    with progress:
        run = run_local_job(db, job_id, settings, on_generation, on_failure)
    (out / "result.json").write_text(json.dumps(run.result, indent=2) + "\n", encoding="utf-8")
    if run.status != JobStatus.COMPLETED:
        fail(f"job {run.status}: {run.message or 'no result'}")
    (out / "result.tir").write_text(result_tir_text(run.context, run.result), encoding="utf-8")
    for axle in result_axles(run.result):  # a per-axle design: each axle's tire as well
        if axle != "both":
            (out / f"result_{axle}.tir").write_text(
                result_tir_text(run.context, run.result, axle), encoding="utf-8"
            )
    write_convergence_plot(run.generations, out / "convergence.png", spec.name or "")
    return run


def _print_table(console, result: dict) -> None:
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from rich.table import Table

    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from sim.omc import get_omc

    t = Table(title=f"best Err {result['best_error']:.4g} %  ({result['stop_reason']})")
    for col in ("OMC", "unit", "target", "found", "Err term [%]"):
        t.add_column(col, justify="right" if col != "OMC" else "left")
    for row in result["omc_table"]:
        d = get_omc(row["omc"])
        v = row["value"]
        t.add_row(
            row["omc"], d.display_unit, f"{d.to_display(row['target']):.5g}",
            "-" if v is None else f"{d.to_display(v):.5g}",
            "-" if row["error"] is None else f"{row['error']:.3g}",
        )  # fmt: skip
    console.print(t)
    sur = result.get("surrogate")
    if sur is not None:
        claim = sur["metamodel_error"]
        console.print(
            f"meta-model stood in for {len(sur['surrogate_omc'] or [])} OMC: "
            f"{sur['real_evaluations']} designs simulated in full (DoE included), "
            f"{sur['partial_evaluations']} partially, {sur['modeled']} only modelled; "
            f"{sur['fallbacks']} fallbacks; best Err actual {result['best_error']:.4g} %, "
            f"meta-model {'-' if claim is None else f'{claim:.4g}'} %"
        )


@keys_app.command("create")
@guarded
def keys_create_command(
    user: Annotated[str, typer.Option("--user", help="User name (created if new).")],
    database_url: DbOption = None,
) -> None:
    """Create an API key for USER; it is printed once and stored hashed."""
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from services.db.engine import Database
    from services.db.migrate import ensure_schema
    from services.security import create_key

    url = _settings(database_url).database_url
    ensure_schema(url)
    with Database(url).transaction() as s:
        key = create_key(s, user)
    print(key)


@keys_app.command("list")
@guarded
def keys_list_command(
    user: Annotated[str | None, typer.Option("--user", help="Only this user's keys.")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
    database_url: DbOption = None,
) -> None:
    """List the API keys (prefix, user, created, revoked); the secrets are never stored."""
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from services.db.engine import Database
    from services.db.migrate import ensure_schema
    from services.security import list_keys

    url = _settings(database_url).database_url
    ensure_schema(url)
    db = Database(url)
    with db.read() as s:
        rows = list_keys(s, user)
    db.dispose()
    if as_json:
        print(json.dumps(rows, indent=2, default=str))
        return
    if not rows:
        print("no keys")
    for r in rows:
        state = "active" if r["revoked_at"] is None else f"revoked {r['revoked_at']:%Y-%m-%d %H:%M}"
        print(f"{r['prefix']}  {r['user']}  created {r['created_at']:%Y-%m-%d %H:%M}  {state}")


@keys_app.command("revoke")
@guarded
def keys_revoke_command(
    prefix: Annotated[str, typer.Argument(help="The key's prefix (from `keys list`) or key.")],
    database_url: DbOption = None,
) -> None:
    """Revoke an API key at once (its next request is 401)."""
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from services.db.engine import Database
    from services.db.migrate import ensure_schema
    from services.security import revoke_key

    url = _settings(database_url).database_url
    ensure_schema(url)
    db = Database(url)
    with db.transaction() as s:
        done = revoke_key(s, prefix)
    db.dispose()
    if not done:
        fail(f"prefix: no active key '{prefix}'")
    print(f"revoked {prefix}")


@db_app.command("upgrade")
@guarded
def db_upgrade_command(
    database_url: DbOption = None,
    revision: Annotated[str, typer.Option(help="Target revision.")] = "head",
) -> None:
    """Migrate the database schema to REVISION (default: the newest)."""
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from services.db.migrate import current_revision, upgrade

    url = _settings(database_url).database_url
    upgrade(url, revision)
    print(f"database at revision {current_revision(url)}")


@guarded
def worker_command(
    concurrency: Annotated[
        int | None, typer.Option("--concurrency", "-c", help="Processes (default TIREOPT_WORKERS).")
    ] = None,
    name: Annotated[
        str | None, typer.Option("--name", "-n", help="Worker node name (default celery@host).")
    ] = None,
    loglevel: Annotated[
        str | None, typer.Option(help="Log level (default $TIREOPT_LOG_LEVEL).")
    ] = None,
) -> None:
    """Run a Celery worker: evaluates batches from the broker and writes results to the DB."""
    # the pool processes limit their threads themselves (worker.app, issue 20): an
    # environment changed here after numba's import would conflict with its next compile
    settings = get_settings()
    n = concurrency or settings.workers
    if n < 1:
        fail(f"--concurrency: must be >= 1 (got {n})")
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from worker.app import app
    from worker.tasks import worker_id

    loglevel = loglevel or settings.log_level
    # Celery installs no handler of its own once a setup_logging receiver is connected
    install_celery_hook(loglevel, settings.log_format == "json", worker=worker_id)
    argv = ["worker", "-P", "prefork", "-c", str(n), "-Q", settings.celery_queue,
            "--without-gossip", "--without-mingle", "-l", loglevel]  # fmt: skip
    if name:
        argv += ["-n", name]
    app.worker_main(argv)


@guarded
def workers_command(
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
    timeout: Annotated[float, typer.Option(help="Seconds to wait for replies.")] = 2.0,
) -> None:
    """List the live Celery workers (name, processes, tasks done)."""
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from services.executors.celery import worker_stats
    from worker.app import app

    stats = worker_stats(app, timeout)
    rows = []
    for wname, st in sorted(stats.items()):
        pool = st.get("pool", {})
        total = st.get("total", {})
        rows.append({
            "name": wname, "pid": st.get("pid"),
            "processes": int(pool.get("max-concurrency") or 0),
            "tasks": int(sum(total.values())) if isinstance(total, dict) else 0,
        })  # fmt: skip
    if as_json:
        print(json.dumps(rows, indent=2))
        return
    if not rows:
        print("no live workers")
        return
    for r in rows:
        print(f"{r['name']}  pid {r['pid']}  processes {r['processes']}  tasks {r['tasks']}")

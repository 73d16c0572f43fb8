"""End-to-end over real HTTP with the generated client (``clients/python``, ``tireopt_client``).

uvicorn serves the app in a background thread on a free loopback port, with the embedded
coordinator and one local worker on a temporary SQLite database. Through the generated
client: list the CV catalogue, upload the MF 6.1 sample tire, read its CVs, submit a tiny GA
job that re-finds the tire's own ``ky_nom``, poll it to COMPLETED, read its result and the
result ``.tir`` (which must parse).
"""

from __future__ import annotations

import socket
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
import uvicorn

from api.main import create_app
from services.config import Settings
from services.db.engine import Database
from services.db.migrate import ensure_schema
from services.security import create_key
from sim.tire.tir_io import parse_tir

REPO_ROOT = Path(__file__).resolve().parents[2]
CLIENT_DIR = REPO_ROOT / "clients" / "python"
MF61_TIR = REPO_ROOT.parent / "shared" / "tires" / "MagicFormula61_Paramerters.tir"
JOB_TIMEOUT_S = 120.0

if str(CLIENT_DIR) not in sys.path:
    sys.path.insert(0, str(CLIENT_DIR))

import tireopt_client  # noqa: E402
from tireopt_client.api.catalog import list_cvs  # noqa: E402
from tireopt_client.api.jobs import create_job, get_job, get_result, get_result_tir  # noqa: E402
from tireopt_client.api.tires import get_tire_cvs, upload_tire  # noqa: E402
from tireopt_client.models import (  # noqa: E402
    CVEntry,
    CVValue,
    JobOut,
    JobSpec,
    JobStatus,
    ResultOut,
    TireOut,
    TireUpload,
)

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def server(tmp_path_factory) -> Iterator[tuple[str, str]]:
    """``(base_url, api_key)`` of a running server; shut down (coordinator too) afterwards."""
    url = f"sqlite:///{tmp_path_factory.mktemp('client') / 'api.db'}"
    ensure_schema(url)
    db = Database(url)
    try:
        with db.transaction() as s:
            key = create_key(s, "client-test")
    finally:
        db.dispose()

    settings = Settings(database_url=url, workers=1, executor="local", poll_s=0.05)
    app = create_app(settings, run_coordinator=True)
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    sock.bind(("127.0.0.1", 0))  # a free port, held until uvicorn serves on it
    port = sock.getsockname()[1]
    config = uvicorn.Config(app, log_level="warning", lifespan="on")
    srv = uvicorn.Server(config)
    thread = threading.Thread(target=srv.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    deadline = time.monotonic() + 30
    while not srv.started:
        if not thread.is_alive() or time.monotonic() > deadline:
            pytest.fail("uvicorn did not start")
        time.sleep(0.05)
    try:
        yield f"http://127.0.0.1:{port}", key
    finally:
        srv.should_exit = True
        thread.join(timeout=30)
        sock.close()
        assert not thread.is_alive(), "uvicorn did not shut down"


def test_generated_client_end_to_end(server):
    """Catalog → upload → CVs → job → COMPLETED → result and result ``.tir``."""
    base_url, key = server
    with tireopt_client.AuthenticatedClient(base_url=base_url, token=key, timeout=60.0) as client:
        cvs = list_cvs.sync(client=client)
        assert isinstance(cvs, list) and len(cvs) >= 50
        for entry in cvs:
            assert isinstance(entry, CVEntry)
            lb, ub = entry.default_bounds
            assert lb < ub, entry.name

        body = TireUpload(name="mf61 sample", tir=MF61_TIR.read_text(errors="replace"))
        tire = upload_tire.sync(client=client, body=body)
        assert isinstance(tire, TireOut), tire
        assert tire.mf_version == "6.1"

        values = get_tire_cvs.sync(tire.id, client=client)
        assert isinstance(values, list) and all(isinstance(v, CVValue) for v in values)
        ky_nom = {v.name: v.value for v in values}["ky_nom"]
        assert ky_nom is not None and ky_nom > 0

        spec = JobSpec.from_dict({
            "name": "client e2e",
            "base_tire": {"tire_id": tire.id},
            "maneuvers": [{"name": "ramp_steer"}],
            "targets_from_tire": {"tire": {"tire_id": tire.id}},
            "design_variables": [{"cv": "ky_nom"}],
            "optimizer": {"strategy": "ga",
                          "settings": {"pop0": 6, "pop_min": 4, "max_generations": 2}},
            "seed": 0,
        })  # fmt: skip
        job = create_job.sync(client=client, body=spec)
        assert isinstance(job, JobOut), job
        assert job.status == JobStatus.QUEUED

        deadline = time.monotonic() + JOB_TIMEOUT_S
        while True:
            job = get_job.sync(job.id, client=client)
            assert isinstance(job, JobOut), job
            if job.status in (JobStatus.COMPLETED, JobStatus.FAILED, JobStatus.CANCELLED):
                break
            assert time.monotonic() < deadline, f"job still {job.status} after {JOB_TIMEOUT_S} s"
            time.sleep(0.25)
        assert job.status == JobStatus.COMPLETED, job.error_message

        result = get_result.sync(job.id, client=client)
        assert isinstance(result, ResultOut), result
        assert result.best_error is not None and result.best_error >= 0
        assert len(result.omc_table) > 0
        assert "ky_nom" in result.cvs.additional_properties

        text = get_result_tir.sync(job.id, client=client)
        assert isinstance(text, str), text
        tir = parse_tir(text)
        assert tir.version == "6.1"

"""A 2xx only after the write is durable (issue 21): ``tireopt serve`` on a disk that fills up.

The server's SQLite file lives on a size-limited tmpfs (a real full disk; where mounting is not
permitted, a file-size limit ``RLIMIT_FSIZE`` on the server process, which fails the same
``write`` calls with EFBIG). Tires are uploaded until the disk is full: every id the server
answered 201 for must be readable afterwards — also after a restart with room again — and
every write that failed must have been answered 5xx (507 for a full disk) with a JSON body,
and be absent. Before the fix the session's commit ran after the response had been sent, so a
201 could name a tire that was never stored.
"""

from __future__ import annotations

import contextlib
import resource
import subprocess
import uuid
from pathlib import Path

import pytest

from tests.api.server import ServeProcess, small_spec
from tests.paths import MF61_TIR

#: Room left for the uploads beyond what the fresh database needs.
HEADROOM_BYTES = 600_000


@contextlib.contextmanager
def small_disk(where: Path, size_bytes: int):
    """A tmpfs of ``size_bytes`` at ``where``; yields ``(path, grow)`` where ``grow()``
    remounts it with 64 MiB. Yields ``None`` if mounting is not permitted."""
    where.mkdir(parents=True, exist_ok=True)
    try:
        subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size_bytes}", "tmpfs",
                        str(where)], check=True, capture_output=True, timeout=30)  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        yield None
        return

    def grow() -> None:
        subprocess.run(["mount", "-o", "remount,size=64m", str(where)], check=True,
                       capture_output=True, timeout=30)  # fmt: skip

    try:
        yield where, grow
    finally:
        subprocess.run(["umount", "-l", str(where)], capture_output=True, timeout=30)


def _upload(client, i: int):
    return client.post("/v1/tires", json={"name": f"t{i}-{uuid.uuid4().hex[:6]}",
                                          "tir": MF61_TIR.read_text()})  # fmt: skip


def test_no_acknowledged_write_is_lost_on_a_full_disk(tmp_path):
    with small_disk(tmp_path / "disk", 1 << 20) as disk:  # 1 MiB: the empty schema fits
        if disk is None:
            pytest.skip("mount not permitted here; see test_..._with_a_file_size_limit")
        path, grow = disk
        server = ServeProcess(tmp_path / "serve", db_path=path / "tireopt.db").start()
        try:
            key = server.create_keys("alice")["alice"]
            acked, refused = [], []
            with server.client(key) as alice:
                for i in range(400):  # each upload stores the .tir text and its parameters
                    r = _upload(alice, i)
                    if r.status_code == 201:
                        acked.append(r.json()["id"])
                        continue
                    assert r.status_code == 507, (r.status_code, r.text)
                    body = r.json()
                    assert body["detail"][0]["type"] == "storage_error", body
                    refused.append(r)
                    if len(refused) >= 5:
                        break
                assert acked and len(refused) >= 5, (len(acked), len(refused))
                # a job can no more be stored than a tire: refused, not acknowledged
                job = alice.post("/v1/jobs", json=small_spec(acked[0]))
                assert job.status_code == 507, job.text
                # every acknowledged id is readable while the disk is still full
                for tid in acked:
                    assert alice.get(f"/v1/tires/{tid}").status_code == 200, tid
            server.kill()
            grow()
            server.start()
            with server.client(key) as alice:
                listed = [t["id"] for t in alice.get("/v1/tires").json()]
                assert listed == acked  # none lost, none of the refused ones stored
                assert alice.post("/v1/jobs", json=small_spec(acked[-1])).status_code == 201
        finally:
            server.kill()


def test_no_acknowledged_write_is_lost_with_a_file_size_limit(tmp_path, monkeypatch):
    """The same with ``RLIMIT_FSIZE``: the database file may not grow beyond its size at
    start plus :data:`HEADROOM_BYTES` (EFBIG: SQLite's "disk I/O error", also a 507)."""
    server = ServeProcess(tmp_path / "serve")
    server.start()  # creates the schema
    key = server.create_keys("alice")["alice"]
    server.kill()
    base = max(p.stat().st_size for p in server.db_path.parent.glob("tireopt.db*"))
    limit = base + HEADROOM_BYTES

    real_popen = subprocess.Popen

    def limited(*args, **kw):
        kw["preexec_fn"] = lambda: resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
        return real_popen(*args, **kw)

    monkeypatch.setattr(subprocess, "Popen", limited)
    server.start()
    monkeypatch.setattr(subprocess, "Popen", real_popen)
    try:
        acked, refused = [], 0
        with server.client(key) as alice:
            for i in range(400):
                r = _upload(alice, i)
                if r.status_code == 201:
                    acked.append(r.json()["id"])
                    continue
                assert r.status_code in (503, 507), (r.status_code, r.text)
                assert r.json()["detail"][0]["type"] == "storage_error"
                refused += 1
                if refused >= 5:
                    break
            assert acked and refused >= 5
        server.kill()
        server.start()  # no limit any more
        with server.client(key) as alice:
            assert [t["id"] for t in alice.get("/v1/tires").json()] == acked
    finally:
        server.kill()

"""SIGKILL of ``tireopt serve`` mid-job leaves no process behind (issue 20).

The local pool's processes and ``multiprocessing``'s resource tracker are children of the serve
process; a SIGKILL gives it no chance to stop them. They must end by themselves: the pool
processes through the parent-death signal and their watchdog
(:mod:`services.executors.process_setup`), the resource tracker once nobody holds its pipe.
Only the serve process is killed here (not its process group, as the other tests' clean-up
does), and every descendant it had must be gone, or a zombie, within 5 s.
"""

from __future__ import annotations

import os
import signal

from tests.api.server import ServeProcess, small_spec, submit
from tests.distributed.procs import alive, children, wait_until
from tests.paths import MF62_TIR

#: The issue's bound: no child of a killed serve process alive after this.
ORPHAN_TIMEOUT_S = 5.0


def descendants(pid: int) -> set[int]:
    """Every process below ``pid`` (children, their children, …)."""
    found: set[int] = set()
    todo = [pid]
    while todo:
        for child in children(todo.pop()):
            if child not in found:
                found.add(child)
                todo.append(child)
    return found


def _cmdline(pid: int) -> str:
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            return f.read().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return ""


def test_sigkill_of_serve_mid_batch_leaves_no_child_alive(tmp_path):
    server = ServeProcess(tmp_path / "serve", workers=2).start()
    try:
        key = server.create_keys("alice")["alice"]
        with server.client(key) as alice:
            tire = alice.post("/v1/tires", json={"name": "mf62", "tir": MF62_TIR.read_text()})
            assert tire.status_code == 201, tire.text
            submit(alice, small_spec(tire.json()["id"], generations=40))
        pid = server.proc.pid

        def busy() -> set[int] | None:
            kids = {p for p in descendants(pid) if alive(p)}
            pool = [p for p in kids if "multiprocessing.spawn" in _cmdline(p)]
            tracker = [p for p in kids if "resource_tracker" in _cmdline(p)]
            leased = server.query("SELECT count(*) FROM individuals WHERE status = 'LEASED'")
            return kids if len(pool) >= 2 and tracker and leased[0][0] > 0 else None

        kids = wait_until(busy, 90.0, "the pool's processes computing a batch", interval_s=0.1)
        os.kill(pid, signal.SIGKILL)  # the serve process alone
        server.proc.wait(timeout=10)
        try:
            wait_until(lambda: not [p for p in kids if alive(p)], ORPHAN_TIMEOUT_S,
                       "every child of the killed serve process gone")  # fmt: skip
        except TimeoutError:
            left = {p: _cmdline(p) for p in kids if alive(p)}
            raise AssertionError(f"alive {ORPHAN_TIMEOUT_S:g} s after SIGKILL: {left}") from None
    finally:
        server.kill()

"""The first thing every simulation process does: one compute thread, and no life after its parent.

Used by the local pool's spawned processes (:class:`services.executors.LocalExecutor`), Celery's
prefork children (``worker.app``) and the benchmarks' pools. Two rules (issue 20, ADR 0008):

**Threads.** N simulation processes on N cores must each compute on one thread. numba reads
``NUMBA_NUM_THREADS`` once, when ``numba`` is imported, and its compiler re-reads the
environment before every compilation: if the variable changed after the thread pool was
launched, that compilation raises ``RuntimeError: Cannot set NUMBA_NUM_THREADS to a different
value once the threads have been launched``. A spawned child usually imports numba before any
initializer runs (``multiprocessing`` re-imports the parent's ``__main__``, and the CLI's
imports reach ``sim``), and a forked child has it from its parent. So :func:`limit_threads`
sets the variable only while numba is not imported yet; once it is, the environment is left as
numba read it and ``numba.set_num_threads`` (legal at any time, per calling thread) limits the
parallel regions instead. BLAS pools already loaded are limited through ``threadpoolctl``;
the ``*_NUM_THREADS`` variables cover libraries loaded later.

**Parent death.** A pool child blocks on a pipe its siblings also hold open, so it never sees
EOF when the parent is killed (SIGKILL leaves no chance to clean up): it would stay alive,
reparented to init, and keep ``multiprocessing``'s resource tracker alive too (the tracker
exits once every holder of its pipe is gone). :func:`exit_with_parent` arranges two things:

* on Linux, ``prctl(PR_SET_PDEATHSIG, SIGKILL)``: the kernel kills the child the moment its
  parent *thread* (the one that spawned it) ends, even while the child computes in compiled
  code holding the GIL. That thread must live as long as the pool: the local pool spawns
  from a thread of its own (:class:`services.executors.LocalExecutor`);
* everywhere, a daemon thread that ends the process once ``os.getppid()`` is no longer the
  parent's pid (checked every :data:`PARENT_POLL_S`; it runs between compiled calls).

Celery's prefork children use the watchdog only: billiard may fork replacements from a
thread that does not live as long as the pool.
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time

from threadpoolctl import threadpool_limits

from services.config import get_settings

#: Thread-count variables of the BLAS/OpenMP runtimes a simulation process may load.
BLAS_THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")

#: Seconds between two looks at the parent.
PARENT_POLL_S = 0.5


def thread_environment(n: int = 1) -> dict[str, str]:
    """The variables that give a process ``n`` compute threads when set *before it starts*
    (the environment of a subprocess, e.g. a Celery worker started by a test or benchmark)."""
    return {var: str(n) for var in ("NUMBA_NUM_THREADS", *BLAS_THREAD_VARS)}


def limit_threads(n: int = 1) -> None:
    """Make this process compute on ``n`` threads, without ever changing what numba read.

    Safe at any point of a process's life: before numba is imported it sets
    ``NUMBA_NUM_THREADS`` (read at import); after, it calls ``numba.set_num_threads(n)`` for
    the calling thread (the one that runs the batches) and leaves the environment alone, so a
    later compilation cannot conflict with the launched thread pool.
    """
    if n < 1:
        raise ValueError(f"threads: must be >= 1 (got {n})")
    for var in BLAS_THREAD_VARS:
        os.environ[var] = str(n)
    if "numba" in sys.modules:
        # deferred: numba is configured only where it was imported (its import costs ~0.5 s)
        import numba

        numba.set_num_threads(min(n, numba.config.NUMBA_NUM_THREADS))
    else:
        os.environ["NUMBA_NUM_THREADS"] = str(n)

    threadpool_limits(limits=n)


def _set_parent_death_signal() -> bool:
    """``prctl(PR_SET_PDEATHSIG, SIGKILL)`` on Linux; False where it is not available."""
    if not sys.platform.startswith("linux"):
        return False

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


#: ``PR_SET_PDEATHSIG`` of ``<linux/prctl.h>``.
_PR_SET_PDEATHSIG = 1


def exit_with_parent(
    parent_pid: int, *, death_signal: bool = True, poll_s: float = PARENT_POLL_S
) -> threading.Thread:
    """End this process when its parent dies (module docstring): the parent-death signal
    (``death_signal``, Linux) and a watchdog thread polling ``os.getppid()``.

    ``parent_pid`` is the pid the parent had when it started this process (passed in, so a
    parent that died before this call is noticed at once). Returns the watchdog thread.
    """
    if death_signal:
        _set_parent_death_signal()

    def watch() -> None:
        while True:
            if os.getppid() != parent_pid:
                os._exit(1)
            time.sleep(poll_s)

    if os.getppid() != parent_pid:  # died before the signal was armed
        os._exit(1)
    thread = threading.Thread(target=watch, name="exit-with-parent", daemon=True)
    thread.start()
    return thread


def init_simulation_process(parent_pid: int, threads: int = 1, death_signal: bool = True) -> None:
    """Initializer of a simulation pool process: :func:`limit_threads`, :func:`exit_with_parent`,
    and a lower CPU priority (``TIREOPT_SIMULATION_NICENESS``, default 19) where the OS has
    one: batch computing yields the CPU to the API and the coordinator of the same machine,
    whose requests are short and interactive (issue 21; at 10 a job poll's p99 was 98 ms on 2
    cores, at 19 26 ms, ``benchmarks/bench_api_load.py``). On an otherwise idle machine it
    costs the batch nothing."""
    limit_threads(threads)
    exit_with_parent(parent_pid, death_signal=death_signal)
    if hasattr(os, "nice"):
        niceness = get_settings().simulation_niceness
        if niceness:
            os.nice(niceness)

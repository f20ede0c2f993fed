"""Run a study's cases as independent tasks: a local process pool, or Ray.

Every case is one call of the study's module-level ``run_case(case)`` in a worker
process, wrapped by :func:`execute_case` (wall time, the error of a raising case, the
numbers made plain JSON so that a computed and a cached result are equal). Two engines
run the same wrapper:

``local`` (the default)
    :class:`concurrent.futures.ProcessPoolExecutor` with the ``forkserver`` start method
    (never ``fork``: numba's threading layer and the progress bar's thread do not survive
    a fork; the fork server imports the engine and the study's module once and forks
    clean single-threaded workers from it, where ``spawn`` re-imports them in every
    worker; ``lar bench studies`` times both) over ``workers`` processes (default: every
    core this process may use). At most ``workers`` cases are in flight, so when a
    worker dies (killed, ``os._exit``: :class:`~concurrent.futures.process.BrokenProcessPool`)
    the suspects are those in flight; each is then rerun alone in a fresh pool, and the
    one that breaks it alone is recorded as failed. The others go on.
``ray``
    ``ray.remote`` tasks and ``ray.wait`` / ``ray.get``: ``ray.init()`` starts a local
    Ray with ``num_cpus=workers`` (no dashboard, on 127.0.0.1; its workers inherit this
    process's environment, with our ``src`` on ``PYTHONPATH``, so the workers Ray
    prestarts serve), or ``address`` joins an existing cluster (its workers receive our
    packages through ``runtime_env["py_modules"]``; their other dependencies must be
    installed there). Ray is stopped at the end if this call (or :func:`ray_session`)
    started it. A task whose worker dies is a failed case (``max_retries=0``).

The same cases give identical numbers on either engine and with any worker count: a
case is a pure function of its fields. Worker processes inherit the environment
unchanged (``ROS_*`` included; no DDS is used). A progress bar (cases done, ETA) is drawn
on stderr only when it is a terminal.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import socket
import sys
import time
import traceback
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from dataclasses import dataclass
from enum import Enum
from typing import Any

from lar_sim_node.errors import LarConfigError
from lar_sim_node.studies.base import Case, CaseResult
from lar_sim_node.studies.cache import plain_values
from lar_sim_node.studies.provenance import PACKAGES, source_root

__all__ = ["EngineKind", "EngineOptions", "default_workers", "execute_case", "ray_session",
           "run_cases"]

log = logging.getLogger(__name__)

RunCase = Callable[[Case], dict[str, Any]]
OnResult = Callable[[CaseResult], None]

DIED = "worker process died while running this case (killed, out of memory or os._exit)"


class EngineKind(Enum):
    """Where the cases run (``--engine``)."""

    LOCAL = "local"
    RAY = "ray"


def default_workers() -> int:
    """Every core this process may run on (``os.sched_getaffinity``, else ``os.cpu_count``)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


@dataclass(frozen=True)
class EngineOptions:
    """How to run the cases.

    Attributes
    ----------
    kind : EngineKind
    workers : int or None
        Worker processes (local pool) or Ray CPUs (local Ray); None: :func:`default_workers`.
    address : str or None
        Ray cluster address (``host:port``, ``ray://host:port`` or ``auto``); None starts
        a local Ray. Only with ``kind=RAY``.
    start_method : str
        Start method of the local pool: ``"forkserver"`` or ``"spawn"``.
    """

    kind: EngineKind = EngineKind.LOCAL
    workers: int | None = None
    address: str | None = None
    start_method: str = "forkserver"

    @property
    def n_workers(self) -> int:
        return self.workers if self.workers is not None else default_workers()

    def describe(self) -> str:
        """``"local pool (2 workers, forkserver)"`` / ``"ray (local, 2 CPUs)"``."""
        if self.kind is EngineKind.LOCAL:
            return f"local pool ({self.n_workers} workers, {self.start_method})"
        where = self.address or f"local, {self.n_workers} CPUs"
        return f"ray ({where})"


def execute_case(run_case: RunCase, case: Case) -> CaseResult:
    """Run one case in this process: the task every engine sends to a worker.

    Returns
    -------
    CaseResult
        ``values`` as plain JSON (see :func:`~lar_sim_node.studies.cache.plain_values`),
        or ``error`` = ``"<ExceptionType>: <message>"`` (last traceback line appended) and
        ``values=None``; ``wall_s`` of the call [s].
    """
    t0 = time.perf_counter()
    try:
        values = run_case(case)
        if not isinstance(values, dict):
            raise TypeError(f"run_case must return a dict, got {type(values).__name__}")
        values = plain_values(values)
    except (Exception, SystemExit) as exc:
        where = traceback.extract_tb(exc.__traceback__)[-1:] if exc.__traceback__ else []
        at = f" (at {where[0].filename.rsplit('/', 1)[-1]}:{where[0].lineno})" if where else ""
        message = " ".join(str(exc).split()) or "(no message)"
        return CaseResult(case, None, error=f"{type(exc).__name__}: {message}{at}",
                          wall_s=time.perf_counter() - t0)
    return CaseResult(case, values, wall_s=time.perf_counter() - t0)


class _Bar:
    """tqdm on a terminal (cases done, ETA), nothing otherwise or with ``lar -q`` (the
    ``lar_sim_node`` logger set above INFO)."""

    def __init__(self, total: int, label: str) -> None:
        self._bar: Any = None
        quiet = logging.getLogger("lar_sim_node").level > logging.INFO  # lar -q
        if total and sys.stderr.isatty() and not quiet:
            from tqdm import tqdm

            tqdm.monitor_interval = 0  # no monitor thread
            self._bar = tqdm(total=total, desc=label, unit="case", file=sys.stderr,
                             dynamic_ncols=True, leave=False)

    def update(self, result: CaseResult) -> None:
        if self._bar is not None:
            self._bar.update(1)
            if not result.ok:
                self._bar.set_postfix_str(f"failed: {result.case.key}")

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def run_cases(run_case: RunCase, cases: Sequence[Case], options: EngineOptions, *,
              on_result: OnResult | None = None, label: str = "cases") -> dict[str, CaseResult]:
    """Run every case; a failing one is recorded and the others go on.

    Parameters
    ----------
    run_case : callable
        The study's module-level per-case function (pickled by reference).
    cases : sequence of Case
        Unique keys.
    options : EngineOptions
    on_result : callable, optional
        Called in this process with each result as it arrives (the cache stores it there,
        so an interrupted run keeps every finished case).
    label : str
        Progress bar label.

    Returns
    -------
    dict
        Case key → :class:`CaseResult`, in the order of ``cases``.

    Raises
    ------
    LarConfigError
        ``workers < 1``; Ray not installed or its cluster not reachable.
    """
    if options.n_workers < 1:
        raise LarConfigError(f"--workers must be >= 1, got {options.n_workers}")
    if not cases:
        return {}
    got: dict[str, CaseResult] = {}
    bar = _Bar(len(cases), label)

    def record(result: CaseResult) -> None:
        got[result.case.key] = result
        bar.update(result)
        if on_result is not None:
            on_result(result)

    try:
        if options.kind is EngineKind.RAY:
            _run_ray(run_case, cases, options, record)
        else:
            _run_local(run_case, cases, options, record)
    finally:
        bar.close()
    return {c.key: got[c.key] for c in cases if c.key in got}


# ------------------------------------------------------------------ local process pool
def _pool(workers: int, start_method: str, run_case: RunCase) -> ProcessPoolExecutor:
    """A pool; a new forkserver first imports the engine and the study's module, so each
    worker forked from it starts with NumPy, numba and the study's imports loaded."""
    ctx = multiprocessing.get_context(start_method)
    if start_method == "forkserver":  # used when the (per-process) server first starts
        ctx.set_forkserver_preload([__name__, getattr(run_case, "__module__", __name__)])
    return ProcessPoolExecutor(max_workers=workers, mp_context=ctx)


def _run_local(run_case: RunCase, cases: Sequence[Case], options: EngineOptions,
               record: OnResult) -> None:
    """The process pool with at most ``workers`` cases in flight (see module notes)."""
    workers = options.n_workers
    pending: deque[Case] = deque(cases)
    solo: deque[Case] = deque()  # suspects of a broken pool, each rerun alone
    in_flight: dict[Future[CaseResult], tuple[Case, bool]] = {}
    pool = _pool(workers, options.start_method, run_case)
    try:
        while pending or solo or in_flight:
            if solo:
                if not in_flight:
                    case = solo.popleft()
                    in_flight[pool.submit(execute_case, run_case, case)] = (case, True)
            else:
                while pending and len(in_flight) < workers:
                    case = pending.popleft()
                    in_flight[pool.submit(execute_case, run_case, case)] = (case, workers == 1)
            done, _ = wait(in_flight, return_when=FIRST_COMPLETED)
            broken = False
            for f in done:
                broken |= _collect(f, in_flight.pop(f), solo, record)
            if broken:  # every other future of this pool fails too: collect them, new pool
                for f in wait(in_flight).done:
                    _collect(f, in_flight.pop(f), solo, record)
                pool.shutdown(wait=True, cancel_futures=True)
                pool = _pool(workers, options.start_method, run_case)
    except BaseException:  # Ctrl-C: drop what has not started, keep what has finished
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def _collect(f: Future[CaseResult], entry: tuple[Case, bool], solo: deque[Case],
             record: OnResult) -> bool:
    """Record a finished future; True when its pool broke (the case goes to ``solo``)."""
    case, alone = entry
    try:
        record(f.result())
    except BrokenProcessPool:
        if alone:
            record(CaseResult(case, None, error=DIED))
        else:
            solo.append(case)
        return True
    except Exception as exc:  # pickling the case or the result failed
        record(CaseResult(case, None, error=f"{type(exc).__name__}: {exc}"))
    return False


# ------------------------------------------------------------------ Ray
def _check_reachable(address: str) -> None:
    """A quick TCP check of ``host:port`` so an unreachable cluster fails in seconds."""
    if address == "auto":
        return
    hostport = address.split("://", 1)[-1]
    host, _, port = hostport.rpartition(":")
    if not host or not port.isdigit():
        raise LarConfigError(f"--address must be HOST:PORT, ray://HOST:PORT or auto, "
                             f"got {address!r}")
    try:
        socket.create_connection((host, int(port)), timeout=3.0).close()
    except OSError as exc:
        raise LarConfigError(f"ray: cluster at {address} is not reachable "
                             f"({exc.strerror or exc})") from None


def _start_ray(options: EngineOptions) -> bool:
    """``ray.init`` unless Ray is already up; True when this call started it."""
    try:
        import ray
    except ImportError:
        raise LarConfigError("--engine ray: ray is not installed "
                             "(pip install ray==2.61.0)") from None
    if ray.is_initialized():
        return False
    root = source_root()
    kwargs: dict[str, Any] = {"include_dashboard": False, "logging_level": logging.WARNING,
                              "log_to_driver": True}
    if options.address:
        _check_reachable(options.address)
        kwargs["address"] = options.address
        kwargs["runtime_env"] = {"py_modules": [str(root / p) for p in PACKAGES]}
    else:  # the local raylet and its workers inherit this environment (PYTHONPATH, ROS_*),
        # so the default runtime env serves: the workers Ray prestarts at init are used
        if str(root) not in os.environ.get("PYTHONPATH", "").split(os.pathsep):
            os.environ["PYTHONPATH"] = os.pathsep.join(
                p for p in (str(root), os.environ.get("PYTHONPATH", "")) if p)
        kwargs.update(num_cpus=options.n_workers, object_store_memory=200 * 2**20,
                      _node_ip_address="127.0.0.1")  # a local Ray stays on loopback
    try:
        ray.init(**kwargs)
    except (ConnectionError, RuntimeError, ValueError) as exc:
        raise LarConfigError(f"ray: cannot start or join ({' '.join(str(exc).split())})") from None
    return True


@contextmanager
def ray_session(options: EngineOptions) -> Iterator[None]:
    """Keep one Ray up for several :func:`run_cases` calls (nothing for the local pool)."""
    if options.kind is not EngineKind.RAY:
        yield
        return
    started = _start_ray(options)
    try:
        yield
    finally:
        if started:
            import ray

            ray.shutdown()


def _run_ray(run_case: RunCase, cases: Iterable[Case], options: EngineOptions,
             record: OnResult) -> None:
    import ray
    from ray.exceptions import RayError

    started = _start_ray(options)
    refs: dict[Any, Case] = {}
    try:
        task = ray.remote(num_cpus=1, max_retries=0)(execute_case)
        refs.update({task.remote(run_case, c): c for c in cases})
        while refs:
            ready, _ = ray.wait(list(refs), num_returns=1)
            for ref in ready:
                case = refs.pop(ref)
                try:
                    record(ray.get(ref))
                except RayError as exc:
                    died = type(exc).__name__ in ("WorkerCrashedError", "NodeDiedError")
                    error = DIED if died else f"{type(exc).__name__}: {' '.join(str(exc).split())}"
                    record(CaseResult(case, None, error=error[:500]))
    except BaseException:
        for ref in refs:  # Ctrl-C: finished cases are already recorded
            ray.cancel(ref, force=True)
        raise
    finally:
        if started:
            ray.shutdown()

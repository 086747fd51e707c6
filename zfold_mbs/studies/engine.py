"""Execution engine of the studies: one pure function over many independent points, serial or on dask.distributed.

Every multi-point study (``zfold sweep``, the flutter map of Eq. 30-31, the
calibration slice) hands its points to an :class:`Engine`. The points are
independent (one linearization and speed sweep each), so the engine only
decides *where* they run; the numbers do not depend on it: each point is the
same deterministic function call with one BLAS thread, in this process or in
a worker process, so a serial run and a distributed run give bit-identical
results (tested).

Backends
--------
* ``workers=1`` and no scheduler: in-process, in order (no dask import).
* ``workers=N > 1``: a ``dask.distributed.LocalCluster`` of N worker processes
  with one thread each (no dashboard, scheduler on a free port), started on
  first use and closed with the engine.
* ``workers=N > 1, main_lane=True``: this process is one of the N lanes. The
  local cluster has N - 1 worker processes and is started in a background
  thread while this process already runs the first tasks; :meth:`Engine.pipeline`
  then hands each task to whichever lane is free first. One worker process
  fewer to spawn, import and keep alive, and no lane idles while the cluster
  starts. Only
  :meth:`Engine.pipeline` uses the lane; the other methods and :attr:`client`
  see the N - 1 workers.
* ``scheduler="tcp://host:port"``: an existing dask cluster; the worker
  machines need the same ``zfold-mbs`` installed. Users who outgrow one
  machine point the same command at their cluster.
* inside a dask task (a study that is itself one task of a larger run, e.g. a
  ``zfold reproduce`` stage): the engine runs the points in order, in that task.
  A worker process cannot start a cluster of its own (no children of daemon
  processes), and handing the points to the enclosing cluster would run two
  Exudyn models in threads of one process (Exudyn is not thread-safe; measured:
  its class factory fails). The enclosing run gets its parallelism from running
  such studies side by side.

Fault tolerance is dask's: a task whose worker dies is rescheduled on another
worker (``distributed.scheduler.allowed-failures``, default 3, before the task
fails). A task may therefore *run* twice, but each task index is reported once:
:meth:`Engine.as_completed` yields every index exactly once, so callers that
store results by point key neither lose nor duplicate a point.

Public API
----------
Engine(workers=1, scheduler=None, main_lane=False)     context manager
in_dask_task() -> bool                whether the caller runs as a task on a dask worker
Engine.map(fn, tasks, bar=None) -> list          results in task order
Engine.as_completed(fn, tasks) -> iterator of (index, result) in completion order
Engine.pipeline(fn, tasks, then) -> count      tasks plus the follow-ups ``then(index, result)`` returns
engine_for(engine, workers, scheduler, main_lane=False)  reuse a given engine or make a private one
"""
from __future__ import annotations

import contextlib
import logging
import queue as _queue
import sys
import threading
import uuid
from collections import deque
from typing import Any, Callable, Iterator, Sequence

from zfold_mbs.errors import InputError, SolverError

__all__ = ["Engine", "engine_for", "in_dask_task", "run_serially_here"]

_SERIAL_HERE = False  # set in a process that is itself one task of a larger run (run_serially_here)


def run_serially_here() -> None:
    """Make every engine of this process serial: it is itself one task of a larger concurrent run
    (a stage process of ``zfold reproduce``), which gets its parallelism from its sibling tasks."""
    global _SERIAL_HERE
    _SERIAL_HERE = True


def in_dask_task() -> bool:
    """True when called from a task running on a dask worker (never imports dask itself)."""
    dist = sys.modules.get("distributed")
    if dist is None:  # a dask worker has imported it: without it this cannot be a task
        return False
    try:
        dist.get_worker()
    except ValueError:
        return False
    return True


class Engine:
    """Where a study's points run (module docstring). Use as a context manager or call :meth:`close`.

    Parameters
    ----------
    workers : int           worker processes of a local cluster (1: in-process, serial)
    scheduler : str | None  address of an existing dask scheduler (``tcp://host:8786``); overrides workers
    main_lane : bool        a local cluster of workers - 1 processes plus this process as a lane of
                            :meth:`pipeline` (module docstring); ignored with a scheduler
    """

    def __init__(self, workers: int = 1, scheduler: str | None = None, main_lane: bool = False):
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise InputError(f"--workers: must be an integer >= 1, got {workers!r}")
        if scheduler is not None and not str(scheduler).strip():
            raise InputError("--scheduler: empty address")
        self.workers, self.scheduler = workers, scheduler
        self.main_lane = bool(main_lane) and scheduler is None and workers > 1
        self._client = None
        self._cluster = None
        self._starter: threading.Thread | None = None
        self._start_error: BaseException | None = None

    # ------------------------------------------------------------------ setup
    @property
    def distributed(self) -> bool:
        """True when points run on dask.distributed (local cluster or scheduler; never inside a dask task
        or a process marked by :func:`run_serially_here`)."""
        return (self.scheduler is not None or self.workers > 1) and not _SERIAL_HERE and not in_dask_task()

    @property
    def client(self):
        """The ``dask.distributed.Client`` (started on first use); None for the serial engine."""
        self._join_starter()
        if self._client is None and self.distributed:
            self._start()
        return self._client

    def _start_in_background(self) -> None:
        """Start the local cluster in a thread (the main-lane pipeline computes meanwhile)."""
        if self._client is not None or self._starter is not None:
            return

        def run():
            try:
                self._start()
            except BaseException as exc:  # noqa: BLE001 - re-raised in the calling thread
                self._start_error = exc

        self._starter = threading.Thread(target=run, name="zfold-engine-start", daemon=True)
        self._starter.start()

    def _join_starter(self) -> None:
        if self._starter is not None:
            self._starter.join()
            self._starter = None
        if self._start_error is not None:
            exc, self._start_error = self._start_error, None
            raise exc

    def _start(self) -> None:
        import dask
        from distributed import Client, LocalCluster

        if self.scheduler is not None:
            try:
                self._client = Client(self.scheduler, timeout="20s")
            except (OSError, TimeoutError, ValueError) as exc:
                raise InputError(f"--scheduler: cannot connect to {self.scheduler!r}: "
                                 f"{str(exc).splitlines()[0] if str(exc) else type(exc).__name__}") from None
            return
        # one thread per worker (the kernels are small dense linear algebra: processes, not threads,
        # give the parallelism); no dashboard (it would compete for port 8787 between users); cluster
        # logs silenced: on a loaded machine a worker heartbeat racing the shutdown logs a traceback
        # that means nothing. Task errors still reach the caller as exceptions.
        # worker environment: dask's default also sets MALLOC_TRIM_THRESHOLD_=65536, which fixes
        # glibc's mmap threshold at 128 KiB, so every temporary array above it is mmap'ed and
        # page-faulted afresh (measured: 0.046 s instead of 0.008 s system time per map point)
        environ = {k: v for k, v in dask.config.get("distributed.nanny.pre-spawn-environ").items()
                   if k != "MALLOC_TRIM_THRESHOLD_"}
        try:
            with dask.config.set({"distributed.nanny.pre-spawn-environ": environ}):
                self._cluster = LocalCluster(n_workers=self.workers - 1 if self.main_lane else self.workers,
                                             threads_per_worker=1, processes=True,
                                             dashboard_address=None, silence_logs=logging.CRITICAL,
                                             # the scheduler's small HTTP server (health routes) on a free port
                                             scheduler_kwargs={"dashboard_address": ":0"})
            self._client = Client(self._cluster)
        except Exception as exc:  # noqa: BLE001 - sockets, process spawning: one line, with the way out
            self.close()
            raise SolverError(f"could not start a local dask cluster of {self.workers} workers "
                              f"({str(exc).splitlines()[0] if str(exc) else type(exc).__name__}); "
                              "run with --workers 1 to stay in this process") from exc

    def close(self) -> None:
        """Close the client and the local cluster (if this engine started one)."""
        if self._starter is not None:
            self._starter.join()
            self._starter, self._start_error = None, None
        if self._client is not None:
            with contextlib.suppress(Exception):
                self._client.close()
        if self._cluster is not None:
            with contextlib.suppress(Exception):
                self._cluster.close()
        self._client = self._cluster = None

    def __enter__(self) -> "Engine":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        where = self.scheduler or (f"local cluster of {self.workers} processes" if self.workers > 1 else "serial")
        if self.main_lane:
            where = f"this process and a local cluster of {self.workers - 1} processes"
        return f"Engine({where})"

    # ------------------------------------------------------------------ work
    def as_completed(self, fn: Callable[[Any], Any], tasks: Sequence[Any]) -> Iterator[tuple[int, Any]]:
        """Yield ``(index, fn(tasks[index]))`` once per task, in completion order.

        An exception raised by `fn` is re-raised here (remaining tasks are cancelled).
        """
        tasks = list(tasks)
        if not tasks:
            return
        if not self.distributed:
            for i, t in enumerate(tasks):
                yield i, fn(t)
            return
        from distributed import as_completed

        client = self.client
        tag = uuid.uuid4().hex[:12]
        keys = [f"zfold-{getattr(fn, '__name__', 'task')}-{tag}-{i}" for i in range(len(tasks))]
        futures = client.map(fn, tasks, key=keys, pure=False, retries=0)
        index = {f.key: i for i, f in enumerate(futures)}
        seen: set[int] = set()
        try:
            for fut in as_completed(futures):
                i = index[fut.key]
                if i in seen:  # defensive: as_completed reports each future once
                    continue
                seen.add(i)
                yield i, fut.result()
        finally:
            pending = [f for f in futures if not f.done()]
            if pending:
                client.cancel(pending)

    def pipeline(self, fn: Callable[[Any], Any], tasks: Sequence[Any],
                 then: Callable[[int, Any], Sequence[Any] | None]) -> int:
        """Run ``fn`` over `tasks` and over the follow-up tasks that ``then(index, result)`` returns.

        ``then`` is called once per task, in completion order, in this process; the tasks it
        returns get the next indices and run ahead of tasks still waiting (dask priority 1),
        so a study can start dependent work as soon as its inputs are known. Returns the
        number of tasks run. An exception raised by `fn` or `then` is re-raised here
        (remaining tasks are cancelled).
        """
        queue = list(tasks)
        if self.main_lane and self.distributed:
            return self._pipeline_main_lane(fn, queue, then)
        if not self.distributed:
            todo, n = list(range(len(queue))), len(queue)
            while todo:
                i = todo.pop(0)
                new = list(then(i, fn(queue[i])) or ())
                queue += new
                todo[:0] = range(n, n + len(new))
                n += len(new)
            return n
        from distributed import as_completed

        client = self.client
        tag = uuid.uuid4().hex[:12]
        name = getattr(fn, "__name__", "task")
        futures = client.map(fn, queue, key=[f"zfold-{name}-{tag}-{i}" for i in range(len(queue))],
                             pure=False, retries=0)
        index = {f.key: i for i, f in enumerate(futures)}
        seen: set[int] = set()
        stream = as_completed(futures)
        try:
            for fut in stream:
                i = index[fut.key]
                if i in seen:  # defensive: as_completed reports each future once
                    continue
                seen.add(i)
                for t in then(i, fut.result()) or ():
                    f = client.submit(fn, t, key=f"zfold-{name}-{tag}-{len(futures)}", pure=False,
                                      retries=0, priority=1)
                    index[f.key] = len(futures)
                    futures.append(f)
                    stream.add(f)
        finally:
            pending = [f for f in futures if not f.done()]
            if pending:
                client.cancel(pending)
        return len(futures)

    def _pipeline_main_lane(self, fn, queue: list, then) -> int:
        """:meth:`pipeline` with this process as one lane (module docstring).

        Tasks wait in one queue, follow-ups ahead of the rest (as the priority of the
        cluster pipeline). Each worker process runs one task at a time and gets the next
        one from the queue the moment it finishes (in the client's callback thread); this
        process takes the head of the queue whenever it is free, and ``then`` runs here,
        in the order in which results are taken up.
        """
        self._start_in_background()
        lock = threading.RLock()   # todo, queue, running; add_done_callback may call back at once
        todo = deque(range(len(queue)))
        done: _queue.SimpleQueue = _queue.SimpleQueue()
        running: dict = {}         # future -> task index, on a worker
        lanes = self.workers - 1
        name, tag = getattr(fn, "__name__", "task"), uuid.uuid4().hex[:12]
        state = {"client": None, "closed": False}

        def feed() -> None:        # with the lock held: every idle worker gets the head of the queue
            client = state["client"]
            while client is not None and not state["closed"] and todo and len(running) < lanes:
                i = todo.popleft()
                fut = client.submit(fn, queue[i], key=f"zfold-{name}-{tag}-{i}", pure=False, retries=0)
                running[fut] = i
                fut.add_done_callback(arrived)

        def arrived(fut) -> None:  # a client thread
            with lock:
                i = running.pop(fut, None)
                if i is not None:
                    done.put((fut, i))
                    feed()

        def finish(i, result) -> None:
            new = list(then(i, result) or ())
            with lock:
                n = len(queue)
                queue.extend(new)
                todo.extendleft(reversed(range(n, n + len(new))))
                feed()

        try:
            while True:
                if state["client"] is None and (self._starter is None or not self._starter.is_alive()):
                    client = self.client   # re-raises a failed start
                    with lock:
                        state["client"] = client
                        feed()
                while True:
                    try:
                        fut, i = done.get_nowait()
                    except _queue.Empty:
                        break
                    finish(i, fut.result())
                with lock:
                    mine = todo.popleft() if todo else None
                    busy = bool(running)
                if mine is not None:
                    finish(mine, fn(queue[mine]))
                elif busy or not done.empty():
                    fut, i = done.get()
                    finish(i, fut.result())
                else:   # nothing queued, nothing on a worker
                    break
        finally:
            with lock:
                state["closed"] = True
                pending = [f for f in running if not f.done()]
            if pending and state["client"] is not None:
                state["client"].cancel(pending)
        return len(queue)

    def map(self, fn: Callable[[Any], Any], tasks: Sequence[Any], bar=None) -> list:
        """``[fn(t) for t in tasks]`` in task order; ``bar.update()`` after each completed task."""
        tasks = list(tasks)
        out: list = [None] * len(tasks)
        for i, r in self.as_completed(fn, tasks):
            out[i] = r
            if bar is not None:
                bar.update()
        return out


@contextlib.contextmanager
def engine_for(engine: Engine | None, workers: int = 1, scheduler: str | None = None,
               main_lane: bool = False) -> Iterator[Engine]:
    """Yield `engine` if given (left open for the caller), else a private one closed on exit."""
    if engine is not None:
        yield engine
        return
    with Engine(workers=workers, scheduler=scheduler, main_lane=main_lane) as e:
        yield e

"""Where an experiment's tasks run: in this process, one after another (the default), or on Dask
distributed (a ``LocalCluster`` of single-threaded worker processes, or an existing cluster's
scheduler).

A task is one unit of an experiment (one mission, one grasp trial, one modelling run): a
module-level function and its arguments, named by a key. Every task carries its own seed, so a
task's result does not depend on where or after which other task it ran; :func:`run_tasks`
returns the results in the order of the tasks it was given, whatever order they finished in.
A worker process that dies while running a task (killed, out of memory, a crash in C++) has
that task run again on another worker by the scheduler, up to ``retries`` times; an exception
raised by the task itself is not retried (a task is deterministic: it would fail the same way
again) and reaches the caller.

Dask is imported only when a cluster is asked for: the serial path, the default, needs none.
"""

from __future__ import annotations

import argparse
import contextlib
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from tqdm import tqdm

from taskgrasp.errors import InvalidInputError, SchedulerUnreachableError

__all__ = ["Task", "run_tasks", "cluster", "add_cluster_arguments", "cluster_from_args"]

#: Times the scheduler of a LocalCluster re-runs a task whose worker died (dask's
#: ``distributed.scheduler.allowed-failures``, 3 by default, said here so that it is ours).
DEFAULT_RETRIES = 3


@dataclass(frozen=True)
class Task:
    """One unit of an experiment: ``fn(*args, **kwargs)``. ``fn`` must be a module-level function
    (a worker process imports it by name); ``key`` (a tuple of str / int / float) names the task
    on the cluster and in error messages and must be unique within one :func:`run_tasks` call."""

    key: tuple
    fn: Callable[..., Any]
    args: tuple = ()
    kwargs: Mapping[str, Any] = field(default_factory=dict)


#: Dask defaults a LocalCluster of ours overrides, each measured on two workers of this project's
#: missions (6 missions, docs/dask.md): Dask spawns its workers with MALLOC_TRIM_THRESHOLD_=65536,
#: which makes glibc hand freed memory back to the system so often that a mission spends 15 %
#: more CPU time (14 times the minor page faults, 1.25 M against 86 k in 3 missions; the same in
#: a plain process given that variable); and its
#: statistical profiler stops the task's thread 100 times a second to read its Python stack
#: (4 %). None unsets the variable (the glibc default, a threshold that adapts to the program).
WORKER_SETTINGS = {"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
                   "distributed.worker.profile.enabled": False}


def _dask_key(task: Task) -> str:
    return "-".join([getattr(task.fn, "__name__", "task")] + [str(k) for k in task.key])


def run_tasks(tasks: Sequence[Task], client: Any = None, *, desc: str = "tasks", unit: str = "task",
              progress: bool = True) -> list[Any]:
    """Runs ``tasks`` and returns their results in the order of ``tasks``. ``client`` None runs
    them here, one after another; a ``distributed.Client`` submits each as one Dask task and
    collects them as they complete. ``progress`` shows a tqdm bar (tasks done of all). Raises
    InvalidInputError for two tasks with the same key; a task's own exception is re-raised."""
    keys = [_dask_key(t) for t in tasks]
    if len(set(keys)) != len(keys):
        dup = next(k for k in keys if keys.count(k) > 1)
        raise InvalidInputError(f"run_tasks: two tasks have the key {dup!r}; keys must be unique")
    bar = tqdm(total=len(tasks), desc=desc, unit=unit, disable=not progress)
    try:
        if client is None:
            out = []
            for t in tasks:
                out.append(t.fn(*t.args, **dict(t.kwargs)))
                bar.update(1)
            return out
        from distributed import as_completed  # deferred: only a cluster run needs Dask

        # pure=False: two runs of one sweep must not be served from the scheduler's memory of
        # an earlier run (the key makes the task's name readable on the dashboard, not unique).
        futures = [client.submit(t.fn, *t.args, key=k, pure=False, **dict(t.kwargs))
                   for t, k in zip(tasks, keys)]
        index = {f.key: i for i, f in enumerate(futures)}
        results: list[Any] = [None] * len(tasks)
        for fut in as_completed(futures):
            results[index[fut.key]] = fut.result()  # re-raises the task's exception here
            bar.update(1)
        return results
    finally:
        bar.close()


def _check_workers(workers: Any) -> int:
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InvalidInputError(f"workers must be an integer >= 1 (1: run here, one task after another), "
                                f"got {workers!r}")
    return workers


@contextlib.contextmanager
def cluster(workers: int = 1, scheduler: str | None = None, *, retries: int = DEFAULT_RETRIES,
            connect_timeout_s: float = 10.0) -> Iterator[Any]:
    """A Dask client for the duration of the ``with`` block, or None (run in this process).

    ``scheduler`` ("tcp://host:8786") connects to a running cluster (its workers and its own
    ``allowed-failures`` setting); otherwise ``workers`` > 1 starts a LocalCluster of that many
    worker processes with one thread each (and ``TASKGRASP_THREADS=1`` in them: the workers
    share the cores instead of each spreading its C++ loops over all of them), whose scheduler
    re-runs a task up to ``retries`` times when its worker dies. ``workers`` 1 yields None.
    Whatever the block started is shut down when it ends. Raises InvalidInputError for
    ``workers`` < 1, both ``workers`` > 1 and a scheduler, or a malformed address, and
    SchedulerUnreachableError when no scheduler answers at ``scheduler`` within
    ``connect_timeout_s`` (s)."""
    _check_workers(workers)
    if isinstance(retries, bool) or not isinstance(retries, int) or retries < 0:
        raise InvalidInputError(f"retries must be an integer >= 0, got {retries!r}")
    if scheduler is not None and workers > 1:
        raise InvalidInputError("give either a scheduler address or a number of workers, not both")
    if scheduler is None and workers == 1:
        yield None
        return
    import dask  # deferred: only a cluster run needs Dask
    from distributed import Client, LocalCluster

    if scheduler is not None:
        if not isinstance(scheduler, str) or ":" not in scheduler:
            raise InvalidInputError(f"scheduler must be an address such as tcp://host:8786, got {scheduler!r}")
        try:
            client = Client(scheduler, timeout=connect_timeout_s)
        except (OSError, TimeoutError) as exc:
            raise SchedulerUnreachableError(
                f"no Dask scheduler answered at {scheduler} within {connect_timeout_s:g} s ({exc})") from exc
        except ValueError as exc:
            raise InvalidInputError(f"scheduler address {scheduler!r} is not one Dask accepts: {exc}") from exc
        with client:
            yield client
        return
    env = {"TASKGRASP_THREADS": "1", "OMP_NUM_THREADS": "1"}
    # The scheduler reads allowed-failures when it starts, the nannies their settings when they
    # spawn: none of it need outlive the start. WORKER_SETTINGS say why the rest is changed.
    with dask.config.set({"distributed.scheduler.allowed-failures": retries, **WORKER_SETTINGS}):
        local = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                             env=env)
    with local, Client(local) as client:
        yield client


def add_cluster_arguments(parser: argparse.ArgumentParser) -> None:
    """``--workers N`` and ``--scheduler ADDRESS`` (one or the other) on an experiment's command line."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--workers", type=int, default=1, metavar="N",
                       help="run the tasks on a local Dask cluster of N single-threaded processes "
                            "(default 1: in this process, one after another)")
    group.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="run the tasks on the Dask cluster whose scheduler is at ADDRESS (tcp://host:8786)")


def cluster_from_args(args: argparse.Namespace) -> contextlib.AbstractContextManager[Any]:
    """:func:`cluster` for the ``--workers`` / ``--scheduler`` of :func:`add_cluster_arguments`."""
    return cluster(workers=args.workers, scheduler=args.scheduler)


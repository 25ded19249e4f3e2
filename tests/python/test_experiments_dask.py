"""Experiment sweeps on Dask distributed (taskgrasp.experiments.dispatch): a sweep on two worker
processes gives exactly the serial results, a task whose worker dies is run again, and bad
``--workers`` / ``--scheduler`` input is one line and exit status 2."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from taskgrasp.errors import InvalidInputError, SchedulerUnreachableError
from taskgrasp.experiments import grasp_counts, grasp_trials, missions, nbv_selectors
from taskgrasp.experiments.dispatch import Task, cluster, run_tasks

#: Keys of a mission's record measured on this machine's clock (compute time): they differ
#: between any two runs, serial or not. Everything else must be identical.
CLOCK_KEYS = {"wall_s", "total_run_s", "base_planning_s", "nbv_planning_s", "pick_planning_s", "planning_s",
              "grasp_planning_s", "other_compute_s", "clear_room_planning_s"}


def _without_clock(run: dict) -> dict:
    return {k: v for k, v in run.items() if k not in CLOCK_KEYS}


@pytest.fixture(scope="module")
def two_workers():
    with cluster(workers=2) as client:
        yield client


def test_nbv_sweep_on_two_workers_is_the_serial_sweep(two_workers):
    args = (("box",), 2, 3, None, "none", (0.02, 1.0))
    serial = nbv_selectors.run(*args)
    parallel = nbv_selectors.run(*args, client=two_workers)
    assert parallel == serial  # no clock in these records: every value, every order


def test_missions_on_two_workers_are_the_serial_missions(two_workers):
    rows = [("4.4", "box", None)]
    serial = missions.run_missions(rows, seeds=2, first_seed=3)
    parallel = missions.run_missions(rows, seeds=2, first_seed=3, client=two_workers)
    assert [r["seed"] for r in parallel[0]["runs"]] == [3, 4]
    assert [_without_clock(r) for r in parallel[0]["runs"]] == [_without_clock(r) for r in serial[0]["runs"]]
    s, p = serial[0]["summary"], parallel[0]["summary"]
    for key in ("missions", "successes", "nbv_scans", "reselected", "motion_execution_s", "grasp_types",
                "failures", "collisions", "l2_error_compensated_cm"):
        assert p[key] == s[key], key


def test_grasp_counts_and_trials_on_two_workers_are_the_serial_ones(two_workers):
    def counts(result):  # the search time is measured on the clock
        return [{k: v for k, v in c.items() if k != "search_s"} for c in result["objects"]["box"]]

    assert counts(grasp_counts.run(["box"], 2000, 0, client=two_workers)) == counts(grasp_counts.run(["box"], 2000, 0))
    # A table-4.3 row's planning and one of its trials: grasps and trial results cross to the
    # workers and back whole.
    row = next(r for r in grasp_trials.THESIS_ROWS if r[0] == "box")
    task = Task(("box",), grasp_trials.plan_row, (row[0], row[1], row[2], ("lateral",), 1, 0))
    serial_plan = grasp_trials.plan_row(*task.args)
    (plan,) = run_tasks([task], two_workers, progress=False)
    assert plan["feasible"] == serial_plan["feasible"] and plan["feasible"]["lateral"] > 0
    grasp = plan["chosen"]["lateral"][0]
    assert grasp.to_dict() == serial_plan["chosen"]["lateral"][0].to_dict()
    (trial,) = run_tasks([Task(("t",), grasp_trials.one_trial, ("box", grasp, 0, (0.005, 2.0)))], two_workers,
                         progress=False)
    here = grasp_trials.one_trial("box", grasp, 0, (0.005, 2.0))
    assert (trial.success, trial.lift_m, trial.failure, trial.contacts) == (here.success, here.lift_m, here.failure,
                                                                            here.contacts)


def _square_late(x: int, delay_s: float) -> int:
    time.sleep(delay_s)
    return x * x


def test_results_come_back_in_task_order_not_completion_order(two_workers):
    # The first task finishes last; run_tasks still returns it first.
    tasks = [Task((x,), _square_late, (x, 0.8 if x == 0 else 0.0)) for x in range(4)]
    assert run_tasks(tasks, two_workers, progress=False) == [0, 1, 4, 9]


def _worker_threads() -> str | None:
    return os.environ.get("TASKGRASP_THREADS")


def test_local_workers_run_single_threaded(two_workers):
    # Two workers on the cores must not each spread their C++ loops over all of them.
    assert run_tasks([Task((0,), _worker_threads)], two_workers, progress=False) == ["1"]


def _worker_memory_and_profiler() -> tuple[str | None, bool]:
    import dask

    return os.environ.get("MALLOC_TRIM_THRESHOLD_"), bool(dask.config.get("distributed.worker.profile.enabled"))


def test_local_workers_keep_glibc_trimming_and_run_no_profiler(two_workers):
    # Dask's MALLOC_TRIM_THRESHOLD_=65536 cost each mission 15 % more CPU time and its profiler
    # another 4 % (docs/dask.md): a LocalCluster of ours runs without either.
    assert run_tasks([Task((0,), _worker_memory_and_profiler)], two_workers, progress=False) == [(None, False)]


def _die_once(marker: str) -> int:
    """Kills its own worker process the first time (no marker yet), returns its pid after."""
    if not os.path.exists(marker):
        Path(marker).write_text(str(os.getpid()))
        os._exit(1)
    return os.getpid()


def test_a_task_whose_worker_dies_is_run_again(tmp_path):
    marker = tmp_path / "died"
    with cluster(workers=2) as client:
        pid = run_tasks([Task(("die",), _die_once, (str(marker),))], client, progress=False)[0]
    assert marker.exists()
    assert pid != int(marker.read_text())  # the second attempt ran in another process


def test_without_retries_a_dead_worker_fails_the_task(tmp_path):
    from distributed import KilledWorker

    with cluster(workers=2, retries=0) as client:
        with pytest.raises(KilledWorker):
            run_tasks([Task(("die",), _die_once, (str(tmp_path / "died"),))], client, progress=False)


def test_serial_run_imports_no_dask():
    code = ("import sys\n"
            "from taskgrasp.experiments import missions\n"
            "from taskgrasp.experiments.dispatch import Task, cluster, run_tasks\n"
            "with cluster(workers=1) as client:\n"
            "    assert client is None\n"
            "    assert run_tasks([Task((x,), abs, (-x,)) for x in range(3)], client, progress=False) == [0, 1, 2]\n"
            "print(sorted(m for m in sys.modules if m.split('.')[0] in ('dask', 'distributed')))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "[]"


@pytest.mark.parametrize("workers", [0, -2, 1.5, True])
def test_bad_worker_counts_are_refused(workers):
    with pytest.raises(InvalidInputError, match="workers must be an integer >= 1"):
        with cluster(workers=workers):
            pass


def test_a_scheduler_and_workers_together_are_refused():
    with pytest.raises(InvalidInputError, match="either a scheduler address or a number of workers"):
        with cluster(workers=2, scheduler="tcp://127.0.0.1:8786"):
            pass


def test_a_malformed_scheduler_address_is_refused():
    with pytest.raises(InvalidInputError, match="scheduler must be an address"):
        with cluster(scheduler="nonsense"):
            pass


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_a_scheduler_that_does_not_answer_is_a_typed_error():
    addr = f"tcp://127.0.0.1:{_closed_port()}"
    with pytest.raises(SchedulerUnreachableError, match=f"no Dask scheduler answered at {addr}"):
        with cluster(scheduler=addr, connect_timeout_s=1.0):
            pass


def test_duplicate_task_keys_are_refused():
    with pytest.raises(InvalidInputError, match="two tasks have the key"):
        run_tasks([Task((1,), _square_late, (1, 0.0)), Task((1,), _square_late, (2, 0.0))], progress=False)


def _experiment(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "taskgrasp.experiments.missions", *args], capture_output=True,
                          text=True, timeout=120)


@pytest.mark.parametrize("module", ["missions", "grasp_trials", "grasp_counts", "registration_overlap",
                                    "nbv_selectors"])
def test_cli_workers_zero_is_one_line_and_exit_2(tmp_path, module):
    r = subprocess.run([sys.executable, "-m", f"taskgrasp.experiments.{module}", "--out", str(tmp_path),
                        "--workers", "0"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "error: workers must be an integer >= 1" in lines[0]
    assert not any(tmp_path.iterdir())  # nothing written


def test_cli_unreachable_scheduler_is_one_line_and_exit_2(tmp_path):
    r = _experiment("--out", str(tmp_path), "--scheduler", f"tcp://127.0.0.1:{_closed_port()}", "--seeds", "1")
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "error: no Dask scheduler answered at tcp://127.0.0.1:" in lines[0]


def test_cli_scheduler_and_workers_together_are_a_usage_error(tmp_path):
    r = _experiment("--out", str(tmp_path), "--scheduler", "tcp://127.0.0.1:8786", "--workers", "2")
    assert r.returncode == 2 and "not allowed with argument" in r.stderr

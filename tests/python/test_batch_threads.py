"""solve_batch releases the GIL: Python runs while it solves, it solves on
the threads asked for, and two threads beat one on two free cores."""
import os
import threading
import time

import numpy as np
import pytest

import innik

POSES = 2000


def panda_poses(panda, n):
    rng = np.random.default_rng(12)
    return panda.fk(rng.uniform(panda.lower, panda.upper, size=(n, panda.dof)))


def test_python_runs_while_solve_batch_solves(panda):
    solver = innik.Solver(panda, time_cap=0, max_starts=40)
    poses = panda_poses(panda, 300)
    done = threading.Event()
    worker = threading.Thread(target=lambda: (solver.solve_batch(poses, 1, threads=1), done.set()))
    ticks = 0
    worker.start()
    while not done.is_set():
        ticks += 1  # advances only while the solving thread does not hold the GIL
        time.sleep(0.001)
    worker.join()
    assert ticks >= 5


def test_solve_batch_solves_on_the_threads_asked_for(panda):
    callers = set()

    def record(q):
        callers.add(threading.get_ident())
        return True

    solver = innik.Solver(panda, time_cap=0, max_starts=40, accept=record)
    poses = panda_poses(panda, 200)
    solver.solve_batch(poses, 1, threads=1)
    assert callers == {threading.get_ident()}  # worker 0 is the calling thread
    callers.clear()
    solver.solve_batch(poses, 1, threads=2)
    assert len(callers) == 2


def test_two_threads_are_faster_than_one(panda):
    solver = innik.Solver(panda, time_cap=0, max_starts=40, seed=0)
    poses = panda_poses(panda, POSES)
    seconds = {}
    for threads in (1, 2):
        t0 = time.perf_counter()
        results = solver.solve_batch(poses, 1, threads=threads)
        seconds[threads] = time.perf_counter() - t0
        assert len(results) == POSES
    ratio = seconds[1] / seconds[2]
    print(f"solve_batch of {POSES} Panda poses: 1 thread {seconds[1]:.3f} s, "
          f"2 threads {seconds[2]:.3f} s, {ratio:.2f}x")
    # Two threads need two free cores: on a machine busy with other work
    # (load >= cores - 1) the ratio says nothing about innik.
    load, cores = os.getloadavg()[0], os.cpu_count() or 1
    if cores < 2 or load >= cores - 1:
        pytest.skip(f"{load:.1f} load on {cores} cores: ratio {ratio:.2f}x not asserted")
    assert ratio > 1.2

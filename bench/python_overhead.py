"""What Python adds to innik.Solver.solve(pose, 10) on Panda, and
solve_batch on 1 vs 2 threads (docs/python.md).

    PYTHONPATH=build/python python3 bench/python_overhead.py [--poses 10000]

The C++ figure is solve_batch on one thread: the same solve() per pose
(time_cap = 0 and a start budget make element i equal solve(pose_i, k)),
looped in C++ with no Python between the calls.
"""
import argparse
import os
import pathlib
import time

import numpy as np

import innik

ROOT = pathlib.Path(__file__).resolve().parents[1]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=10000)
    parser.add_argument("-k", type=int, default=10)
    parser.add_argument("--max-starts", type=int, default=100)
    parser.add_argument("--chunk", type=int, default=250)
    args = parser.parse_args()

    robot = innik.load_urdf(str(ROOT / "robots" / "panda.urdf"))
    rng = np.random.default_rng(0)
    poses = robot.fk(rng.uniform(robot.lower, robot.upper, size=(args.poses, robot.dof)))
    solver = innik.Solver(robot, time_cap=0, max_starts=args.max_starts)

    def timed(run):
        t0 = time.perf_counter()
        result = run()
        return time.perf_counter() - t0, result

    # Interleaved in chunks of poses, so that a shared machine's load, which
    # comes and goes, falls on the three ways alike.
    t_python = t_cpp = t_two = 0.0
    python, cpp = [], []
    for begin in range(0, args.poses, args.chunk):
        chunk = poses[begin:begin + args.chunk]
        t, out = timed(lambda: [solver.solve(p, args.k) for p in chunk])
        t_python, python = t_python + t, python + out
        t, out = timed(lambda: solver.solve_batch(chunk, args.k, threads=1))
        t_cpp, cpp = t_cpp + t, cpp + out
        t_two += timed(lambda: solver.solve_batch(chunk, args.k, threads=2))[0]

    same = all(np.array_equal(a.joints, b.joints) for a, b in zip(python, cpp))
    n = args.poses
    print(f"Panda, {n} poses, k = {args.k}, max_starts = {args.max_starts}, time_cap = 0, "
          f"interleaved in chunks of {args.chunk}; load {os.getloadavg()[0]:.1f} "
          f"on {os.cpu_count()} cores")
    print(f"  Python loop of solver.solve:    {1e3 * t_python / n:.4f} ms per solve")
    print(f"  C++ loop (solve_batch, 1 thread): {1e3 * t_cpp / n:.4f} ms per solve")
    print(f"  Python overhead: {100 * (t_python / t_cpp - 1):+.1f} % "
          f"({1e6 * (t_python - t_cpp) / n:.1f} us per call); same solutions: {same}")
    print(f"  solve_batch 2 threads: {t_two:.2f} s vs 1 thread {t_cpp:.2f} s: "
          f"{t_cpp / t_two:.2f}x")


if __name__ == "__main__":
    main()

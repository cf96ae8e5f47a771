"""Panda from Python: solutions for one pose, then solve_near along a
straight line of the tip, printing how far the joints move per step.

    PYTHONPATH=build/python python3 examples/python/panda.py
"""
import pathlib

import numpy as np

import innik

ROOT = pathlib.Path(__file__).resolve().parents[2]

robot = innik.load_urdf(str(ROOT / "robots" / "panda.urdf"))
print(f"{robot.dof} joints: {', '.join(robot.joint_names)}")

# Five distinct solutions for one pose: the tip 0.4, 0.2, 0.5 m, pointing down.
solver = innik.Solver(robot, time_cap=0.05)
pose = np.array([0.4, 0.2, 0.5, 0.0, 1.0, 0.0, 0.0])
s = solver.solve(pose, 5)
print(f"{int(s.converged.sum())}/{len(s)} converged ({s.summary.termination}, "
      f"{s.summary.starts} starts, {1e3 * s.seconds:.2f} ms)")
for q, p, r in zip(s.joints, s.position_errors, s.rotation_errors):
    print("  " + " ".join(f"{v:+.3f}" for v in q) + f"   {p:.1e} m  {r:.1e} rad")

# A straight line of 20 cm along y, orientation fixed: each step starts from
# the last configuration, so the joints move continuously.
q = s.joints[0]
largest = 0.0
for y in np.linspace(0.2, 0.0, 21)[1:]:
    step = solver.solve_near([0.4, y, 0.5, 0.0, 1.0, 0.0, 0.0], q)
    if not step.converged[0]:
        raise SystemExit(f"no solution at y = {y:.3f}")
    jump = np.abs(step.joints[0] - q).max()
    largest = max(largest, jump)
    q = step.joints[0]
    print(f"y {y:.3f} m: largest joint change {jump:.4f} rad")
print(f"the line in 20 steps of 1 cm: no joint moved more than {largest:.4f} rad in a step")

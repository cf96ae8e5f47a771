"""innik.Solver from Python: the same answers as the C++ CLI, valid
solutions, poses as vectors or transforms, accept, determinism."""
import numpy as np
import pytest

import innik
from conftest import PANDA_URDF, run_cli

POSE = [0.4, 0.2, 0.5, 0.0, 1.0, 0.0, 0.0]
POSE_TEXT = ",".join(str(v) for v in POSE)
NEAR = [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8]


def test_solve_near_equals_the_cli(panda):
    # A cap far beyond need: both stop at found-k, so only the seed decides.
    cli = run_cli("solve", "--robot", PANDA_URDF, "--pose", POSE_TEXT, "-k", "3", "--seed", "5",
                  "--time-cap-ms", "5000", "--near", ",".join(map(str, NEAR)))
    s = innik.Solver(panda, time_cap=5.0, seed=5).solve_near(POSE, NEAR, 3)
    assert cli["termination"] == s.summary.termination == "found-k"
    assert cli["starts"] == s.summary.starts
    np.testing.assert_allclose(s.joints, [x["joints"] for x in cli["solutions"]], atol=1e-12)
    np.testing.assert_allclose(s.seeds, [x["seed"] for x in cli["solutions"]], atol=1e-12)
    np.testing.assert_allclose(s.errors, [x["error"] for x in cli["solutions"]], rtol=1e-9, atol=1e-15)


def test_solve_gives_k_distinct_converged_solutions_that_reach_the_pose(panda):
    s = innik.Solver(panda, time_cap=0, max_starts=500, seed=1).solve(POSE, 5)
    assert s.joints.shape == (5, 7) and s.seeds.shape == (5, 7)
    assert s.converged.all() and s.summary.termination == "found-k"
    assert (s.position_errors <= 1e-6).all() and (s.rotation_errors <= 1e-6).all()
    reached = panda.fk(s.joints)
    np.testing.assert_allclose(reached[:, :3], np.tile(POSE[:3], (5, 1)), atol=1e-6)
    assert (s.joints >= panda.lower).all() and (s.joints <= panda.upper).all()
    gaps = [np.abs(a - b).max() for i, a in enumerate(s.joints) for b in s.joints[i + 1:]]
    assert min(gaps) > 1e-2  # distinct
    assert s.summary.starts >= 5 and s.summary.seconds == s.seconds > 0 and len(s) == 5


def test_a_start_budget_makes_solves_repeat_exactly(panda):
    solver = innik.Solver(panda, time_cap=0, max_starts=200, seed=9)
    a, b = solver.solve(POSE, 4), solver.solve(np.array(POSE), 4)
    np.testing.assert_array_equal(a.joints, b.joints)
    other = innik.Solver(panda, time_cap=0, max_starts=200, seed=10).solve(POSE, 4)
    assert np.abs(other.joints - a.joints).max() > 1e-3  # the seed matters


def test_a_transform_is_the_same_target_as_its_pose(panda):
    q = np.array([0.3, -0.4, 0.2, -2.1, 0.1, 1.9, 0.5])
    pose = panda.fk(q)
    qw, qx, qy, qz = pose[3:]
    r = np.array([
        [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
        [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
        [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)]])
    t = np.eye(4)
    t[:3, :3], t[:3, 3] = r, pose[:3]
    s = innik.Solver(panda, time_cap=0, max_starts=100, seed=2).solve(t, 2)
    # The same target to rounding (its last bits also seed the starts).
    np.testing.assert_allclose(s.pose, pose, atol=1e-12)
    assert s.converged.all()
    np.testing.assert_allclose(panda.fk(s.joints)[:, :3], [pose[:3]] * 2, atol=1e-6)


def test_solve_near_puts_the_nearest_first_and_stays_near(panda):
    q = np.array([0.3, -0.4, 0.2, -2.1, 0.1, 1.9, 0.5])
    s = innik.Solver(panda, time_cap=0, max_starts=100).solve_near(panda.fk(q), q + 0.01, 3)
    d = np.linalg.norm(s.joints - (q + 0.01), axis=1)
    assert (np.diff(d) >= 0).all() and d[0] < 0.05 and s.converged[0]


def test_accept_rejects_solutions_and_is_counted(panda):
    seen = []

    def elbow_down(q):
        seen.append(np.array(q))
        return q[1] < 0

    s = innik.Solver(panda, time_cap=0, max_starts=400, seed=3, accept=elbow_down).solve(POSE, 3)
    assert seen and all(isinstance(q, np.ndarray) and q.shape == (7,) for q in seen)
    assert (s.joints[s.converged][:, 1] < 0).all()
    assert s.summary.rejected == sum(1 for q in seen if q[1] >= 0)


def test_an_exception_in_accept_reaches_the_caller(panda):
    def broken(q):
        raise KeyError("no")

    solver = innik.Solver(panda, time_cap=0, max_starts=50, accept=broken)
    with pytest.raises(KeyError):
        solver.solve(POSE, 1)
    with pytest.raises(KeyError):
        solver.solve_batch(np.tile(POSE, (4, 1)), 1, threads=2)


def test_solve_batch_equals_solve_row_by_row(panda):
    rng = np.random.default_rng(4)
    poses = panda.fk(rng.uniform(panda.lower, panda.upper, size=(6, 7)))
    solver = innik.Solver(panda, time_cap=0, max_starts=60, seed=4)
    batch = solver.solve_batch(poses, 2, threads=2)
    assert isinstance(batch, list) and len(batch) == 6
    for pose, b in zip(poses, batch):
        np.testing.assert_array_equal(b.joints, solver.solve(pose, 2).joints)


def test_a_planar_arm_solves_two_values():
    arm = innik.planar_arm(4)
    s = innik.Solver(arm, time_cap=0, max_starts=100).solve([1.5, 0.8], 3)
    assert s.joints.shape == (3, 4) and s.converged.all()
    np.testing.assert_allclose(arm.fk(s.joints), [[1.5, 0.8]] * 3, atol=1e-6)

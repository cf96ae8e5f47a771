"""A model file from Python: it carries its robot, its seeds equal the C++
CLI's, and it seeds innik.Solver."""
import numpy as np

import innik
from conftest import PANDA_MODEL, run_cli

POSE = [0.4, 0.2, 0.5, 0.0, 1.0, 0.0, 0.0]


def test_model_seeds_equal_the_cli_seeds():
    cli = run_cli("solve", "--model", PANDA_MODEL, "--pose", ",".join(map(str, POSE)), "-k", "8",
                  "--seed", "11", "--no-refine")
    seeds = innik.load_model(PANDA_MODEL).seeds(POSE, 8, seed=11)
    assert seeds.shape == (8, 7)
    np.testing.assert_allclose(seeds, [x["seed"] for x in cli["solutions"]], rtol=0, atol=1e-12)


def test_a_model_carries_its_robot(panda):
    model = innik.load_model(PANDA_MODEL)
    assert model.method == "conditional" and model.dof == 7 and model.pose_dim == 7
    assert model.robot.id == panda.id


def test_a_model_seeds_the_solver():
    model = innik.load_model(PANDA_MODEL)
    solver = innik.Solver(model, time_cap=0, max_starts=200, seed=1)
    assert solver.name.startswith("model")
    s = solver.solve(POSE, 4)
    assert s.converged.all()
    np.testing.assert_allclose(model.robot.fk(s.joints)[:, :3], [POSE[:3]] * 4, atol=1e-6)


def test_temperature_changes_the_seeds():
    model = innik.load_model(PANDA_MODEL)
    cold, warm = model.seeds(POSE, 16, temperature=0.1), model.seeds(POSE, 16)
    assert cold.std(axis=0).sum() < warm.std(axis=0).sum()

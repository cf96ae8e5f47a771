"""innik: inverse kinematics of redundant robots with invertible neural networks.

    import innik
    robot = innik.load_urdf("robots/panda.urdf")
    solver = innik.Solver(robot, time_cap=0.005)
    s = solver.solve([0.4, 0.2, 0.5, 0, 1, 0, 0], 5)   # s.joints: (5, 7)

docs/python.md describes the whole API.
"""

from ._innik import (
    Model,
    Robot,
    Solutions,
    Solver,
    Summary,
    load_model,
    load_urdf,
    planar_arm,
)

__all__ = [
    "Model",
    "Robot",
    "Solutions",
    "Solver",
    "Summary",
    "load_model",
    "load_urdf",
    "planar_arm",
]

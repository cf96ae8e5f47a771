"""Bad input raises ValueError or an OSError with the library's one-line
message naming the argument; nothing crashes and nothing is returned."""
import numpy as np
import pytest

import innik
from conftest import PANDA_MODEL, PANDA_URDF, ROOT

POSE = [0.4, 0.2, 0.5, 0.0, 1.0, 0.0, 0.0]


@pytest.fixture(scope="module")
def solver(panda):
    return innik.Solver(panda, time_cap=0, max_starts=20)


@pytest.mark.parametrize("pose, starts", [
    ([0.4, np.nan, 0.5, 0, 1, 0, 0], "pose"),
    ([0.4, 0.2, np.inf, 0, 1, 0, 0], "pose"),
    ([1e999, 0.2, 0.5, 0, 1, 0, 0], "pose"),   # overflows to inf
    ([], "pose"),
    ([0.4, 0.2, 0.5], "pose"),                  # too few values
    (POSE + [0.0], "pose"),                      # too many
    ([0.4, 0.2, 0.5, 0, 3, 0, 0], "pose"),     # a quaternion far from unit norm
    (np.zeros((3, 3)), "pose"),
    (np.zeros((4, 4)), "pose"),                  # last row not 0 0 0 1
    (np.diag([2.0, 1.0, 1.0, 1.0]), "pose"),     # not rigid
    ("0.4,0.2", "pose"),                         # text is not numbers
    ([[0.4, 0.2, 0.5, 0, 1, 0, 0]], "pose"),   # one row is not a pose
])
def test_bad_poses_raise_value_error_naming_pose(solver, pose, starts):
    with pytest.raises(ValueError, match=f"^{starts}") as e:
        solver.solve(pose, 1)
    assert "\n" not in str(e.value)


@pytest.mark.parametrize("k", [0, -1, 100001])
def test_bad_k_raises(solver, k):
    with pytest.raises(ValueError, match="^k"):
        solver.solve(POSE, k)
    with pytest.raises(ValueError, match="^k"):
        solver.solve_batch(np.array([POSE]), k)


def test_bad_current_configuration_raises(solver):
    with pytest.raises(ValueError, match=r"^q_current: expected 7"):
        solver.solve_near(POSE, np.zeros(6))
    with pytest.raises(ValueError, match=r"^q_current\[2\]: must be finite"):
        solver.solve_near(POSE, [0, 0, np.nan, -1, 0, 1, 0])


def test_bad_batches_raise(solver):
    with pytest.raises(ValueError, match="^poses: expected 7 columns"):
        solver.solve_batch(np.zeros((3, 6)), 1)
    with pytest.raises(ValueError, match="^poses"):
        solver.solve_batch(np.zeros(7), 1)
    with pytest.raises(ValueError, match="^threads"):
        solver.solve_batch(np.array([POSE]), 1, threads=-1)


@pytest.mark.parametrize("options, name", [
    ({"time_cap": -1.0}, "time_cap"),
    ({"time_cap": 0, "max_starts": 0}, "time_cap"),
    ({"max_starts": -3}, "max_starts"),
    ({"position_tolerance": 0.0}, "position_tolerance"),
    ({"rotation_tolerance": np.nan}, "rotation_tolerance"),
    ({"distinct": 0.0}, "distinct"),
    ({"local_method": "simplex"}, "local_method"),
    ({"max_iterations": 0}, "max_iterations"),
    ({"starts_per_k": 0}, "starts_per_k"),
    ({"temperature": 0.0}, "temperature"),
    ({"accept": 3}, "accept"),
])
def test_bad_options_raise_naming_the_option(panda, options, name):
    with pytest.raises(ValueError, match=f"^{name}") as e:
        innik.Solver(panda, **options)
    assert "\n" not in str(e.value)


def test_unknown_options_and_robots_raise(panda):
    with pytest.raises(TypeError):
        innik.Solver(panda, time_limit=1.0)
    with pytest.raises(ValueError, match="^robot"):
        innik.Solver("robots/panda.urdf")


def test_missing_files_raise_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError, match="nothing.urdf"):
        innik.load_urdf(str(tmp_path / "nothing.urdf"))
    with pytest.raises(FileNotFoundError, match="nothing.innik"):
        innik.load_model(str(tmp_path / "nothing.innik"))


def test_a_directory_as_model_raises_os_error(tmp_path):
    with pytest.raises(OSError, match=str(tmp_path)):
        innik.load_model(str(tmp_path))


def flipped(data):
    data = bytearray(data)
    data[1] ^= 0x08  # header length + 2048: the JSON header ends elsewhere
    return bytes(data)


@pytest.mark.parametrize("name, damage, says", [
    ("truncated.innik", lambda d: d[:100], "truncated.innik"),
    ("empty.innik", lambda d: b"", "empty.innik"),
    ("garbage.innik", lambda d: b"\xff" * 64, "header length"),
    ("header.innik", lambda d: d[:8] + b"[" + d[9:], "header.innik"),  # not a JSON object
    ("flipped.innik", flipped, "flipped.innik"),
])
def test_broken_model_files_raise_os_error(tmp_path, name, damage, says):
    bad = tmp_path / name
    bad.write_bytes(damage(open(PANDA_MODEL, "rb").read()))
    with pytest.raises(OSError, match=says) as e:
        innik.load_model(str(bad))
    assert "\n" not in str(e.value)


CHAIN = """<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
    <axis xyz="AXIS"/><limit lower="LOWER" upper="1" effort="0" velocity="0"/></joint>
  <joint name="j2" type="JTYPE"><parent link="b"/><child link="c"/>
    <limit lower="-1" upper="1" effort="0" velocity="0"/></joint></robot>"""


@pytest.mark.parametrize("axis, lower, joint, says", [
    ("0 0 0", "-1", "revolute", "joint 'j1': <axis> is zero"),
    ("0 0 1", "2", "revolute", "joint 'j1': <limit> lower 2 is above upper 1"),
    ("0 0 1", "-1", "floating", "joint 'j2': floating"),
    ("0 0 1", "nan", "revolute", "j1"),
])
def test_bad_urdfs_raise_value_error_naming_the_element(tmp_path, axis, lower, joint, says):
    bad = tmp_path / "bad.urdf"
    bad.write_text(CHAIN.replace("AXIS", axis).replace("LOWER", lower).replace("JTYPE", joint))
    with pytest.raises(ValueError, match=f"^{bad}: .*{says}"):
        innik.load_urdf(str(bad))


def test_bad_urdf_files_and_links_raise_value_error(tmp_path):
    broken = tmp_path / "broken.urdf"
    broken.write_text("<robot name='x'><link name='a'>")
    with pytest.raises(ValueError, match="broken.urdf: not a valid URDF"):
        innik.load_urdf(str(broken))
    with pytest.raises(ValueError, match=str(tmp_path)):
        innik.load_urdf(str(tmp_path))  # a directory
    with pytest.raises(ValueError, match=r"link 'nowhere' \(tip\)"):
        innik.load_urdf(PANDA_URDF, tip="nowhere")
    with pytest.raises(ValueError, match="no movable joint"):
        innik.load_urdf(PANDA_URDF, base="panda_link8")


def test_arguments_of_the_wrong_type_raise_type_error(solver):
    with pytest.raises(TypeError):
        solver.solve(POSE, "ten")
    with pytest.raises(TypeError):
        solver.solve(POSE, 10**20)  # beyond a C int


def test_bad_planar_arms_raise():
    with pytest.raises(ValueError, match="^dof"):
        innik.planar_arm(1)


def test_a_transform_for_a_position_only_chain_raises():
    robot = innik.load_urdf(str(ROOT / "robots" / "panda.urdf"), position_only=True)
    with pytest.raises(ValueError, match="^pose: a transform needs a full-pose chain"):
        innik.Solver(robot).solve(np.eye(4), 1)

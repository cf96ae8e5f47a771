"""Robot.fk against an independent forward kinematics: the URDF parsed with
xml.etree, the joint transforms composed in numpy."""
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import innik
from conftest import PANDA_URDF


def rotation_rpy(r, p, y):
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx  # URDF: fixed-axis roll, pitch, yaw


def rotation_axis(axis, angle):
    a = np.asarray(axis) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k  # Rodrigues


def transform(rotation, translation):
    t = np.eye(4)
    t[:3, :3], t[:3, 3] = rotation, translation
    return t


def urdf_chain(path):
    """The joints from the root link to the end of the chain, in order."""
    joints = {j.find("parent").get("link"): j for j in ET.parse(path).getroot().iter("joint")}
    children = {j.find("child").get("link") for j in joints.values()}
    link = next(parent for parent in joints if parent not in children)
    chain = []
    while link in joints:
        chain.append(joints[link])
        link = joints[link].find("child").get("link")
    return chain


def numpy_fk(chain, q):
    t = np.eye(4)
    i = 0
    for j in chain:
        o = j.find("origin")
        xyz = [float(v) for v in o.get("xyz").split()]
        rpy = [float(v) for v in o.get("rpy").split()]
        t = t @ transform(rotation_rpy(*rpy), xyz)
        if j.get("type") != "fixed":
            axis = [float(v) for v in j.find("axis").get("xyz").split()]
            t = t @ transform(rotation_axis(axis, q[i]), np.zeros(3))
            i += 1
    return t


def quaternion(r):
    """(qw, qx, qy, qz) of a rotation matrix, qw >= 0."""
    qw = np.sqrt(max(0.0, 1 + np.trace(r))) / 2
    qx = np.copysign(np.sqrt(max(0.0, 1 + r[0, 0] - r[1, 1] - r[2, 2])) / 2, r[2, 1] - r[1, 2])
    qy = np.copysign(np.sqrt(max(0.0, 1 - r[0, 0] + r[1, 1] - r[2, 2])) / 2, r[0, 2] - r[2, 0])
    qz = np.copysign(np.sqrt(max(0.0, 1 - r[0, 0] - r[1, 1] + r[2, 2])) / 2, r[1, 0] - r[0, 1])
    return np.array([qw, qx, qy, qz])


def test_panda_fk_equals_numpy_fk_of_the_urdf(panda):
    chain = urdf_chain(PANDA_URDF)
    rng = np.random.default_rng(3)
    q = rng.uniform(panda.lower, panda.upper, size=(200, panda.dof))
    poses = panda.fk(q)
    assert poses.shape == (200, 7)
    for qi, pose in zip(q, poses):
        t = numpy_fk(chain, qi)
        np.testing.assert_allclose(pose[:3], t[:3, 3], atol=1e-12)
        want = quaternion(t[:3, :3])
        # q and -q are one rotation: compare up to sign (qw near 0).
        err = min(np.abs(pose[3:] - want).max(), np.abs(pose[3:] + want).max())
        assert err < 1e-9


def test_fk_of_one_vector_is_one_pose_and_equals_the_batch_row(panda):
    q = np.linspace(-0.5, 0.5, panda.dof)
    one = panda.fk(q)
    assert one.shape == (7,)
    np.testing.assert_array_equal(one, panda.fk(q[None, :])[0])
    np.testing.assert_array_equal(one, panda.fk(list(q)))


def test_panda_names_and_limits_come_from_the_urdf(panda):
    chain = [j for j in urdf_chain(PANDA_URDF) if j.get("type") != "fixed"]
    assert panda.dof == 7 and panda.pose_dim == 7
    assert panda.joint_names == [j.get("name") for j in chain]
    np.testing.assert_array_equal(panda.lower, [float(j.find("limit").get("lower")) for j in chain])
    np.testing.assert_array_equal(panda.upper, [float(j.find("limit").get("upper")) for j in chain])


def test_position_only_chain_gives_positions(panda):
    robot = innik.load_urdf(PANDA_URDF, position_only=True)
    q = np.zeros((3, 7))
    q[:, 3] = -1.0
    assert robot.pose_dim == 3
    np.testing.assert_array_equal(robot.fk(q), panda.fk(q)[:, :3])


def test_planar_arm_fk_is_the_papers_formula():
    arm = innik.planar_arm(4)
    q = np.array([[0.1, -0.2, 0.3, 0.4]])
    angles = np.cumsum(q[0])
    lengths = np.array([0.5, 0.5, 0.5, 1.0])
    want = [np.sum(lengths * np.cos(angles)), np.sum(lengths * np.sin(angles))]
    np.testing.assert_allclose(arm.fk(q)[0], want, atol=1e-15)
    assert arm.joint_names is None and arm.pose_dim == 2


@pytest.mark.parametrize("q", [np.zeros(6), np.zeros((2, 8)), np.zeros((2, 3, 7)), [np.nan] * 7])
def test_fk_refuses_wrong_shapes_and_nan(panda, q):
    with pytest.raises(ValueError, match="^q: "):
        panda.fk(q)

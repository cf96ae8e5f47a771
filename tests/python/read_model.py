"""Reads an innik model with numpy alone and runs its INN forward once.

    python3 read_model.py MODEL [THETA ...]   (THETA: dof joint angles, rad)

A conditional model (metadata "conditional") also gets its network run
backwards at z = 0 for the pose x = f(THETA): conditional_seed = g^-1(0; c(x)).
A model of a URDF chain also shows the URDF it carries (metadata "urdf").
"""
import json
import struct
import sys

import numpy as np


def read_innik(path):
    with open(path, "rb") as f:
        n = struct.unpack("<Q", f.read(8))[0]
        header = json.loads(f.read(n))
        data = f.read()
    meta = header.pop("__metadata__")
    dtypes = {"F32": "<f4", "F64": "<f8", "I64": "<i8", "I32": "<i4", "U8": "u1"}
    tensors = {}
    for name, v in header.items():
        begin, end = v["data_offsets"]
        tensors[name] = np.frombuffer(data[begin:end], dtype=dtypes[v["dtype"]]).reshape(v["shape"])
    return meta, tensors


def inn_forward(meta, t, theta):
    """g(theta) = [pose features, z] for one joint vector, in float64; theta is
    padded with zeros to the INN's width (wider than the arm for a spatial
    arm's full pose: docs/model-format.md)."""
    cfg = json.loads(meta["inn"])
    n, c = cfg["dim"], cfg["clamp"]
    d1 = n // 2  # u1: the first floor(n/2) entries, u2 the rest

    def subnet(k, j, u):  # dense layers y = u W + b, ReLU between them
        for layer in range(cfg["hidden_layers"] + 1):
            u = u @ t[f"block{k}.net{j}.layer{layer}.weight"] + t[f"block{k}.net{j}.layer{layer}.bias"]
            if layer < cfg["hidden_layers"]:
                u = np.maximum(u, 0.0)
        return u

    def soft_clamp(s):
        return c * (2 / np.pi) * np.arctan(s / c)

    x = np.zeros(n)
    x[: len(theta)] = np.asarray(theta, dtype=np.float64)
    for k in range(cfg["blocks"]):
        u1, u2 = x[:d1], x[d1:]
        r2 = subnet(k, 2, u2)  # [s2_raw, t2]
        v1 = u1 * np.exp(soft_clamp(r2[:d1])) + r2[d1:]
        r1 = subnet(k, 1, v1)  # [s1_raw, t1]
        v2 = u2 * np.exp(soft_clamp(r1[: n - d1])) + r1[n - d1:]
        x = np.concatenate([v1, v2])
        if k < cfg["blocks"] - 1:
            x = x[t[f"perm{k}"]]  # out[i] = in[perm[i]]
    return x


def cond_inverse(meta, t, z, pose):
    """theta = g^-1(z; c) of the conditional network (docs/conditional.md)."""
    cfg = json.loads(meta["conditional"])
    n, c = cfg["dim"], cfg["clamp"]
    d1 = n // 2
    cond = (np.asarray(pose, dtype=np.float64) - t["cond.mean"][: len(pose)]) / t["cond.std"][: len(pose)]
    if cfg["softflow"]:
        cond = np.concatenate([cond, [0.0]])  # SoftFlow level 0 at test time

    def subnet(k, j, u):  # input [u, c]
        u = np.concatenate([u, cond])
        for layer in range(cfg["hidden_layers"] + 1):
            u = u @ t[f"cond.block{k}.net{j}.layer{layer}.weight"] + t[f"cond.block{k}.net{j}.layer{layer}.bias"]
            if layer < cfg["hidden_layers"]:
                u = np.maximum(u, 0.0)
        return u

    def soft_clamp(s):
        return c * (2 / np.pi) * np.arctan(s / c)

    x = np.asarray(z, dtype=np.float64)
    for k in reversed(range(cfg["blocks"])):
        if k < cfg["blocks"] - 1:
            y = np.empty(n)
            y[t[f"cond.perm{k}"]] = x  # undo out[i] = in[perm[i]]
            x = y
        v1, v2 = x[:d1], x[d1:]
        r1 = subnet(k, 1, v1)
        u2 = (v2 - r1[n - d1:]) * np.exp(-soft_clamp(r1[: n - d1]))
        r2 = subnet(k, 2, u2)
        u1 = (v1 - r2[d1:]) * np.exp(-soft_clamp(r2[:d1]))
        x = np.concatenate([u1, u2])
    return x[: cfg["dof"]]


def planar_fk(robot, theta):
    lengths = json.loads(robot[len("planar"):])
    angles = np.cumsum(theta)
    return np.array([np.dot(lengths, np.cos(angles)), np.dot(lengths, np.sin(angles))])


meta, t = read_innik(sys.argv[1])
print("robot", meta["robot"])
if "urdf" in meta:  # a URDF chain's file, byte for byte, and the options that pick the chain
    print("urdf", len(meta["urdf"].encode()), "bytes", meta["urdf_options"])
print("density", meta.get("density", "none"))  # a conditional model has none
print("tensors", len(t))
for name in ("density.mean", "density.joint_mean"):
    if name in t:
        print(name, " ".join(repr(float(v)) for v in t[name]))
dof = int(meta["dof"])
theta = [float(v) for v in sys.argv[2:]] or [0.1] * dof
if "inn" in meta:  # the ex-post network (version-2 conditional files have none)
    print("g(theta)", " ".join(repr(float(v)) for v in inn_forward(meta, t, theta)))
if "conditional" in meta and meta["robot"].startswith("planar"):
    pose = planar_fk(meta["robot"], theta)
    dim = json.loads(meta["conditional"])["dim"]
    seed = cond_inverse(meta, t, np.zeros(dim), pose)
    print("conditional_seed", " ".join(repr(float(v)) for v in seed))
    print("conditional_seed_error", repr(float(np.linalg.norm(planar_fk(meta["robot"], seed) - pose))))

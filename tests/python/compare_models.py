"""Compares two innik model files with nothing but the standard library:

    python3 compare_models.py BEFORE AFTER

Exits 1 unless every tensor (name, dtype, shape, bytes) is the same in both;
prints the metadata keys added, removed and changed. Used to check that a
rewrite of a model's metadata (innik embed-robot) left its weights alone.
"""
import json
import struct
import sys


def read(path):
    with open(path, "rb") as f:
        n = struct.unpack("<Q", f.read(8))[0]
        header = json.loads(f.read(n))
        data = f.read()
    meta = header.pop("__metadata__")
    tensors = {}
    for name, v in header.items():
        begin, end = v["data_offsets"]
        tensors[name] = (v["dtype"], v["shape"], data[begin:end])
    return meta, tensors


(meta_a, tensors_a), (meta_b, tensors_b) = read(sys.argv[1]), read(sys.argv[2])
differ = sorted(k for k in tensors_a.keys() | tensors_b.keys() if tensors_a.get(k) != tensors_b.get(k))
print("%s: %d tensors, %d differ%s" % (sys.argv[2], len(tensors_b), len(differ),
                                      (": " + ", ".join(differ)) if differ else ""))
print("metadata added:", sorted(meta_b.keys() - meta_a.keys()),
      "removed:", sorted(meta_a.keys() - meta_b.keys()),
      "changed:", sorted(k for k in meta_a.keys() & meta_b.keys() if meta_a[k] != meta_b[k]))
sys.exit(1 if differ else 0)

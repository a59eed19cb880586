# Shared by the blender_*.py checks: run inside Blender
# (blender -b --factory-startup --python-exit-code 1 --python X.py -- args).
import json
import struct
import sys


def args():
    return sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []


def obj_vertices(path):
    """The `v` lines of an OBJ, in file order."""
    with open(path) as f:
        return [tuple(float(x) for x in line.split()[1:4]) for line in f if line.startswith("v ")]


def glb_json(path):
    with open(path, "rb") as f:
        data = f.read()
    magic, _, _ = struct.unpack_from("<4sII", data, 0)
    assert magic == b"glTF", path + ": not a GLB"
    length, kind = struct.unpack_from("<I4s", data, 12)
    assert kind == b"JSON"
    return json.loads(data[20:20 + length])


def max_error(got, want):
    """Largest coordinate difference, relative to the coordinate's size (float32 storage)."""
    assert len(got) == len(want), "%d vertices, wanted %d" % (len(got), len(want))
    return max(abs(a - b) / max(1.0, abs(b)) for p, q in zip(got, want) for a, b in zip(p, q))


class Checks:
    def __init__(self):
        self.failed = 0
        self.passed = 0

    def check(self, name, ok, detail=""):
        print(("ok   " if ok else "FAIL ") + name + ("" if ok else ": " + detail), flush=True)
        if ok:
            self.passed += 1
        else:
            self.failed += 1

    def finish(self):
        print("%d passed, %d failed" % (self.passed, self.failed), flush=True)
        # With --python-exit-code 1, an uncaught exception makes Blender exit 1.
        if self.failed:
            raise SystemExit(1)

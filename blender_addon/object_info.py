"""Per-object data the Object Info node reads (colour, alpha, pass index, random), as Cycles
takes it from Blender: the object's colour (Object ▸ Viewport Display), its pass index, and
a random id — the depsgraph's for an instance, else a hash of the object's name (lookup3 of
a base-37 string hash) — mapped to [0, 1] as ``float(id) / 0xFFFFFFFF`` in single
precision."""

import numpy as np

M32 = 0xFFFFFFFF


def _rot(x, k):
    return ((x << k) | (x >> (32 - k))) & M32


def hash_uint2(kx: int, ky: int) -> int:
    """Bob Jenkins' lookup3 final mix of two words (Cycles' ``hash_uint2``)."""
    a = b = c = (0xDEADBEEF + (2 << 2) + 13) & M32
    a, b = (a + kx) & M32, (b + ky) & M32
    c = ((c ^ b) - _rot(b, 14)) & M32
    a = ((a ^ c) - _rot(c, 11)) & M32
    b = ((b ^ a) - _rot(a, 25)) & M32
    c = ((c ^ b) - _rot(b, 16)) & M32
    a = ((a ^ c) - _rot(c, 4)) & M32
    b = ((b ^ a) - _rot(a, 14)) & M32
    c = ((c ^ b) - _rot(b, 24)) & M32
    return c


def hash_string(s: str) -> int:
    h = 0
    for ch in s.encode("utf-8"):
        h = (h * 37 + ch) & M32
    return h


def random_id(obj, inst) -> int:
    if inst is not None and getattr(inst, "is_instance", False):
        return int(inst.random_id) & M32
    return hash_uint2(hash_string(obj.name), 0)


def object_info(obj, inst) -> dict:
    c = [float(x) for x in getattr(obj, "color", (1.0, 1.0, 1.0, 1.0))]
    rnd = float(np.float32(random_id(obj, inst)) * np.float32(1.0 / M32))
    return {"color": [max(0.0, x) for x in c[:3]], "alpha": c[3] if len(c) > 3 else 1.0,
            "pass_index": float(getattr(obj, "pass_index", 0)), "random": min(max(rnd, 0.0), 1.0)}

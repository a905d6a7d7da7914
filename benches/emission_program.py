"""Cost of emission from a node program: a 1 × 1 m lamp at 1 m over a diffuse floor, seen
from the side (pt 48², 64 spp, one thread), lamp emission constant vs an image texture
× strength through the program (Emission Color ← Image Texture). CPU time (process_time),
best of N runs. Run: .venv/bin/python benches/emission_program.py [N]"""

import sys
import time

import numpy as np

import penumbra


def scene(textured: bool):
    s = penumbra.Scene()
    s.add_material("floor", {"type": "diffuse", "base_color": [0.5, 0.5, 0.5]})
    p = np.array([[-2, -2, 0], [2, -2, 0], [2, 2, 0], [-2, 2, 0]], np.float32)
    i = np.array([[0, 1, 2], [0, 2, 3]], np.uint32)
    s.add_instance(s.add_mesh("floor", p, i), np.eye(4), "floor")
    if textured:
        t = s.add_texture("lamp", np.random.default_rng(1).random((16, 16, 3), np.float32), wrap="clamp")
        lamp = {"type": "diffuse", "base_color": [0, 0, 0],
                "nodes": [{"type": "tex_image", "texture": t},
                          {"type": "vector_math", "operation": "multiply",
                           "inputs": {"vector": [0, "color"], "vector_001": 2.5}}],
                "inputs": {"emission": [1, "vector"]}}
    else:
        lamp = {"type": "diffuse", "base_color": [0, 0, 0], "emission": [1.25, 1.25, 1.25]}
    s.add_material("lamp", lamp)
    q = np.array([[-0.5, -0.5, 1], [-0.5, 0.5, 1], [0.5, 0.5, 1], [0.5, -0.5, 1]], np.float32)  # faces down
    uv = np.array([[0, 0], [0, 1], [1, 1], [1, 0]], np.float32)
    s.add_instance(s.add_mesh("lamp", q, i, uvs=uv, material_ids=np.array([1, 1], np.uint32)), np.eye(4), "lamp")
    cam = np.array([[1, 0, 0, 0], [0, 0.5, -0.866, -2.6], [0, 0.866, 0.5, 1.2], [0, 0, 0, 1]], np.float64)
    s.set_camera({"type": "pinhole", "transform": cam, "fov": 55.0})
    return s


def cpu(s, method, n):
    best = 1e9
    for _ in range(n):
        t = time.process_time()
        penumbra.render(s, method, spp=64, size=(48, 48), seed=1, threads=1)
        best = min(best, time.process_time() - t)
    return best


if __name__ == "__main__":
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    for method in ("pt", "bdpt", "lt"):
        a, b = cpu(scene(False), method, n), cpu(scene(True), method, n)
        print(f"{method}: constant {a:.3f} s, program {b:.3f} s, x{b / a:.2f} (CPU, best of {n})")

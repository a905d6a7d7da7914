"""Node programs: cost per shading point of a 20-node program against constant inputs
(issue #18's goal: at most 1.5x).

(a) eval: the program alone, ``penumbra.eval_nodes`` over 200k points (ns per evaluation;
    includes about 150 ns of per-point array handling).
(b) render: a Principled plane under a sun and a sky, path traced (pt, 64x64, 32 spp, one
    thread, best of 3): constant inputs against the same BSDF fed by the 20-node program
    (noise, Voronoi, checker, ramps, mixes, math) on base colour, roughness and metallic.
    The ratio of render times is the cost per shading point relative to constants (the
    images differ only in what the program computes).
Numbers: out/bench-nodes.json (and printed). ``--quick``: 8 spp, 50k points.
"""

from __future__ import annotations

import json
import os
import sys
import time

import numpy as np

import penumbra

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
QUICK = "--quick" in sys.argv

NODES = [
    {"type": "tex_coord"},                                                                  # 0
    {"type": "mapping", "vector_type": "point", "inputs": {"vector": [0, "object"],
     "rotation": [0.0, 0.0, 0.4], "scale": [2.0, 2.0, 2.0]}},                               # 1
    {"type": "tex_noise", "inputs": {"vector": [1, "vector"], "scale": 4.0, "detail": 3.0}}, # 2
    {"type": "tex_voronoi", "inputs": {"vector": [1, "vector"], "scale": 3.0}},              # 3
    {"type": "tex_checker", "inputs": {"vector": [0, "uv"], "scale": 6.0}},                  # 4
    {"type": "math", "operation": "multiply", "inputs": {"value": [2, "fac"], "value_001": 1.5}},  # 5
    {"type": "math", "operation": "power", "inputs": {"value": [5, "value"], "value_001": 2.0}},   # 6
    {"type": "map_range", "inputs": {"value": [6, "value"], "from_min": 0.2, "from_max": 1.4}},   # 7
    {"type": "color_ramp", "elements": [[0.0, [0.1, 0.1, 0.4]], [0.5, [0.8, 0.3, 0.1]],
     [1.0, [0.9, 0.9, 0.7]]], "inputs": {"fac": [7, "result"]}},                            # 8
    {"type": "mix", "data_type": "rgba", "blend_type": "multiply",
     "inputs": {"factor": 0.6, "a": [8, "color"], "b": [3, "color"]}},                      # 9
    {"type": "hue_saturation", "inputs": {"color": [9, "result"], "saturation": 1.2}},      # 10
    {"type": "gamma", "inputs": {"color": [10, "color"], "gamma": 1.1}},                    # 11
    {"type": "mix", "data_type": "rgba", "blend_type": "overlay",
     "inputs": {"factor": [4, "fac"], "a": [11, "color"], "b": [0.5, 0.5, 0.5]}},           # 12
    {"type": "invert", "inputs": {"fac": 0.1, "color": [12, "result"]}},                    # 13
    {"type": "math", "operation": "multiply_add", "inputs": {"value": [4, "fac"],
     "value_001": 0.4, "value_002": 0.2}},                                                  # 14
    {"type": "math", "operation": "add", "inputs": {"value": [14, "value"], "value_001": [3, "distance"]}},  # 15
    {"type": "clamp", "inputs": {"value": [15, "value"], "min": 0.05, "max": 0.9}},         # 16
    {"type": "math", "operation": "greater_than", "inputs": {"value": [2, "fac"], "value_001": 0.6}},  # 17
    {"type": "math", "operation": "multiply", "inputs": {"value": [17, "value"], "value_001": 0.8}},    # 18
    {"type": "bright_contrast", "inputs": {"color": [13, "color"], "contrast": 0.1}},      # 19
]
INPUTS = {"base_color": [19, "color"], "roughness": [16, "result"], "metallic": [18, "value"]}

#: 20 cheap nodes (no noise / Voronoi): coordinates, checker, math, ramps, mixes, colour ops
CHEAP = [
    {"type": "tex_coord"},                                                                   # 0
    {"type": "mapping", "inputs": {"vector": [0, "uv"], "rotation": [0.0, 0.0, 0.3]}},      # 1
    {"type": "tex_checker", "inputs": {"vector": [1, "vector"], "scale": 8.0}},              # 2
    {"type": "separate_xyz", "inputs": {"vector": [1, "vector"]}},                           # 3
    {"type": "math", "operation": "sine", "inputs": {"value": [3, "x"]}},                    # 4
    {"type": "math", "operation": "multiply_add", "inputs": {"value": [4, "value"], "value_001": 0.5, "value_002": 0.5}},  # 5
    {"type": "math", "operation": "power", "inputs": {"value": [3, "y"], "value_001": 2.0}},  # 6
    {"type": "math", "operation": "add", "inputs": {"value": [5, "value"], "value_001": [6, "value"]}},  # 7
    {"type": "map_range", "inputs": {"value": [7, "value"], "from_max": 2.0}},               # 8
    {"type": "color_ramp", "elements": [[0.0, [0.1, 0.1, 0.4]], [1.0, [0.9, 0.6, 0.2]]],
     "inputs": {"fac": [8, "result"]}},                                                      # 9
    {"type": "mix", "data_type": "rgba", "blend_type": "multiply",
     "inputs": {"factor": 0.5, "a": [9, "color"], "b": [2, "color"]}},                      # 10
    {"type": "hue_saturation", "inputs": {"color": [10, "result"], "saturation": 1.1}},     # 11
    {"type": "invert", "inputs": {"fac": 0.1, "color": [11, "color"]}},                     # 12
    {"type": "gamma", "inputs": {"color": [12, "color"], "gamma": 1.2}},                    # 13
    {"type": "bright_contrast", "inputs": {"color": [13, "color"], "contrast": 0.1}},      # 14
    {"type": "math", "operation": "multiply_add", "inputs": {"value": [2, "fac"], "value_001": 0.4, "value_002": 0.2}},  # 15
    {"type": "clamp", "inputs": {"value": [15, "value"], "min": 0.05, "max": 0.9}},         # 16
    {"type": "math", "operation": "greater_than", "inputs": {"value": [8, "result"], "value_001": 0.6}},  # 17
    {"type": "math", "operation": "multiply", "inputs": {"value": [17, "value"], "value_001": 0.8}},  # 18
    {"type": "mix", "data_type": "rgba", "blend_type": "screen",
     "inputs": {"factor": 0.2, "a": [14, "color"], "b": [0.3, 0.3, 0.3]}},                  # 19
]
CHEAP_INPUTS = {"base_color": [19, "result"], "roughness": [16, "result"], "metallic": [18, "value"]}
#: 20 nodes with session 8's: brick, blackbody, wavelength, RGB curves, geometry, object info
_CURVE = [[(i / 256) ** 0.8, i / 256, (i / 256) ** 1.3] for i in range(257)]
NEW = [
    {"type": "tex_coord"},                                                                   # 0
    {"type": "geometry"},                                                                    # 1
    {"type": "object_info"},                                                                 # 2
    {"type": "tex_brick", "inputs": {"vector": [0, "object"], "scale": 4.0}},                # 3
    {"type": "separate_xyz", "inputs": {"vector": [1, "position"]}},                         # 4
    {"type": "math", "operation": "multiply_add", "inputs": {"value": [4, "x"], "value_001": 3000.0,
     "value_002": 5000.0}},                                                                  # 5
    {"type": "blackbody", "inputs": {"temperature": [5, "value"]}},                          # 6
    {"type": "math", "operation": "multiply_add", "inputs": {"value": [4, "y"], "value_001": 150.0,
     "value_002": 560.0}},                                                                   # 7
    {"type": "wavelength", "inputs": {"wavelength": [7, "value"]}},                          # 8
    {"type": "mix", "data_type": "rgba", "blend_type": "mix",
     "inputs": {"factor": [3, "fac"], "a": [6, "color"], "b": [8, "color"]}},               # 9
    {"type": "rgb_curves", "table": _CURVE, "inputs": {"color": [9, "result"]}},             # 10
    {"type": "mix", "data_type": "rgba", "blend_type": "multiply",
     "inputs": {"factor": 0.5, "a": [10, "color"], "b": [3, "color"]}},                     # 11
    {"type": "vector_math", "operation": "dot_product", "inputs": {"vector": [1, "tangent"],
     "vector_001": [0.3, 0.5, 0.2]}},                                                        # 12
    {"type": "math", "operation": "add", "inputs": {"value": [12, "value"], "value_001": [2, "random"]}},  # 13
    {"type": "clamp", "inputs": {"value": [13, "value"], "min": 0.05, "max": 0.9}},         # 14
    {"type": "hue_saturation", "inputs": {"color": [11, "result"], "saturation": 1.1}},     # 15
    {"type": "mix", "data_type": "rgba", "blend_type": "screen",
     "inputs": {"factor": 0.2, "a": [15, "color"], "b": [2, "color"]}},                     # 16
    {"type": "math", "operation": "greater_than", "inputs": {"value": [3, "fac"], "value_001": 0.5}},  # 17
    {"type": "math", "operation": "multiply", "inputs": {"value": [17, "value"], "value_001": 0.8}},  # 18
    {"type": "bright_contrast", "inputs": {"color": [16, "result"], "contrast": 0.1}},     # 19
]
NEW_INPUTS = {"base_color": [19, "color"], "roughness": [14, "result"], "metallic": [18, "value"]}
PROGRAMS = {"procedural (noise, Voronoi, checker + 17)": (NODES, INPUTS),
            "cheap (checker, math, ramps, mixes)": (CHEAP, CHEAP_INPUTS),
            "session 8 nodes (brick, blackbody, wavelength, curves, geometry, object info)": (NEW, NEW_INPUTS)}
BASE = {"type": "principled", "base_color": [0.6, 0.4, 0.3], "roughness": 0.4, "metallic": 0.0}


def scene(program=None) -> penumbra.Scene:
    s = penumbra.Scene()
    m = dict(BASE)
    if program:
        m["nodes"], m["inputs"] = program
    s.add_material("m", m)
    p = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float32)
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float32)
    mid = s.add_mesh("plane", p, np.array([[0, 1, 2], [0, 2, 3]], np.uint32), uvs=uv)
    s.add_instance(mid, np.eye(4), name="plane")
    s.add_light("sun", {"type": "distant", "direction": [0.0, 0.6, -0.8], "irradiance": [3, 3, 3], "angle": 5.0})
    s.set_environment({"color": [0.2, 0.2, 0.2]})
    s.set_camera(look_at([0.0, -1.6, 1.4], [0.0, 0.0, 0.0], 60.0))
    return s


def look_at(eye, target, fov):
    e, t = np.array(eye, float), np.array(target, float)
    f = (t - e) / np.linalg.norm(t - e)
    x = np.cross(f, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(x, f)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = x, y, -f, e
    return {"type": "pinhole", "transform": m.tolist(), "fov": fov}


def best_of(f, n=3):
    t = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        t.append(time.perf_counter() - t0)
    return min(t)


def main():
    out = {}
    n = 50_000 if QUICK else 200_000
    rng = np.random.default_rng(1)
    g = rng.random((n, 3), dtype=np.float32)
    spp = 8 if QUICK else 32
    render = lambda s: penumbra.render(s, "pt", spp=spp, size=(64, 64), threads=1)  # noqa: E731
    base = scene()
    render(base)  # warm-up
    t_const = best_of(lambda: render(base))
    out["constant_render_seconds"] = t_const
    lines = [f"pt 64x64 {spp} spp, 1 thread; constant inputs: {t_const:.3f} s"]
    for name, (nodes, inputs) in PROGRAMS.items():
        mat = dict(BASE, nodes=nodes, inputs=inputs)
        penumbra.eval_nodes(mat, g[:10, :2].copy(), generated=g[:10], object=g[:10])
        sec = best_of(lambda: penumbra.eval_nodes(mat, g[:, :2].copy(), generated=g, object=g * 2 - 1))
        s = scene((nodes, inputs))
        t = best_of(lambda: render(s))
        out[name] = {"nodes": len(nodes), "eval_ns": sec / n * 1e9, "render_seconds": t, "ratio": t / t_const}
        lines.append(f"{len(nodes)}-node {name}: {sec / n * 1e9:.0f} ns per evaluation; "
                     f"render {t:.3f} s, {t / t_const:.2f}x constant (goal <= 1.5x)")
    print("\n".join(lines))
    os.makedirs(os.path.join(ROOT, "out"), exist_ok=True)
    with open(os.path.join(ROOT, "out", "bench-nodes.json"), "w") as f:
        json.dump(out, f, indent=1)


if __name__ == "__main__":
    main()

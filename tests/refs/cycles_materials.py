"""Render the `materials` scene (tests/blender/scenes.py) with Cycles through bpy: the committed
reference of tests/blender/test_materials_cycles.py. Run by `make refs` with the bpy venv:

    .venv-bpy/bin/python tests/refs/cycles_materials.py [SPP]

Writes tests/refs/materials-64-cycles.exr and tests/refs/materials-64-cycles.json (versions,
settings, time, per-sphere means)."""

import json
import os
import platform
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path[:0] = [os.path.join(ROOT, "tests", "blender"), os.path.join(ROOT, "python")]

import bpy  # noqa: E402
import numpy as np  # noqa: E402

import scenes  # noqa: E402


def main():
    spp = int(sys.argv[1]) if len(sys.argv) > 1 else 8192
    scenes.materials_scene(engine="CYCLES", spp=spp)
    out = os.path.join(HERE, "materials-64-cycles.exr")
    t0 = time.time()
    img = scenes.render_exr(out)
    seconds = time.time() - t0
    masks = scenes.sphere_masks()
    means = {k: [float(v) for v in img[m, :3].mean(axis=0)] for k, m in masks.items()}
    c = bpy.context.scene.cycles
    meta = {
        "command": f".venv-bpy/bin/python tests/refs/cycles_materials.py {spp}",
        "blender": bpy.app.version_string,
        "numpy": np.__version__,
        "machine": f"{platform.machine()}, {os.cpu_count()} cores",
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "seconds": round(seconds, 1),
        "cycles": {"samples": c.samples, "adaptive": c.use_adaptive_sampling, "denoise": c.use_denoising,
                   "max_bounces": c.max_bounces, "clamp": [c.sample_clamp_direct, c.sample_clamp_indirect],
                   "blur_glossy": c.blur_glossy, "filter": [c.pixel_filter_type, c.filter_width],
                   "seed": c.seed},
        "sphere_means": means,
    }
    with open(os.path.join(HERE, "materials-64-cycles.json"), "w") as f:
        json.dump(meta, f, indent=2)
        f.write("\n")
    print(json.dumps(meta, indent=2))


if __name__ == "__main__":
    main()

"""Render the ray-visibility variants (tests/blender/visibility_scenes.py) with Cycles
through bpy: the committed references of tests/blender/test_visibility_cycles.py. Run by
`make refs` with the bpy venv:

    .venv-bpy/bin/python tests/refs/cycles_visibility.py [SPP] [VARIANT ...]

Writes tests/refs/visibility-48-cycles.npz (one f32 [48, 48, 4] image per variant) and
tests/refs/visibility-48-cycles.json (versions, settings, seconds, region means)."""

import json
import os
import platform
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path[:0] = [os.path.join(ROOT, "tests", "blender"), os.path.join(ROOT, "python")]

import bpy  # noqa: E402
import numpy as np  # noqa: E402

import visibility_scenes as vs  # noqa: E402


def main():
    spp = int(sys.argv[1]) if len(sys.argv) > 1 else 4096
    names = sys.argv[2:] or list(vs.VARIANTS)
    npz = os.path.join(HERE, "visibility-48-cycles.npz")
    meta_path = os.path.join(HERE, "visibility-48-cycles.json")
    images = dict(np.load(npz)) if os.path.exists(npz) else {}
    meta = json.load(open(meta_path)) if os.path.exists(meta_path) else {"variants": {}}
    import penumbra

    tmp = tempfile.mkdtemp()
    for name in names:
        scene = vs.build(name, engine="CYCLES", spp=spp)
        scene.render.filepath = os.path.join(tmp, f"{name}.exr")
        t0 = time.time()
        bpy.ops.render.render(write_still=True)
        img = penumbra.read_exr(scene.render.filepath).astype(np.float32)
        images[name] = img
        meta["variants"][name] = {"seconds": round(time.time() - t0, 1),
                                  "region_means": vs.region_means(img).round(6).tolist()}
        print(name, meta["variants"][name]["seconds"], "s", flush=True)
    c = bpy.context.scene.cycles
    meta.update({
        "command": f".venv-bpy/bin/python tests/refs/cycles_visibility.py {spp}",
        "blender": bpy.app.version_string,
        "machine": f"{platform.machine()}, {os.cpu_count()} cores",
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "cycles": {"samples": c.samples, "adaptive": c.use_adaptive_sampling, "denoise": c.use_denoising,
                   "max_bounces": c.max_bounces, "filter": [c.pixel_filter_type, c.filter_width],
                   "seed": c.seed},
    })
    np.savez_compressed(npz, **images)
    with open(meta_path, "w") as f:
        json.dump(meta, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()

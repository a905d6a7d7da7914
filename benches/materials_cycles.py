"""`materials` scene (tests/blender/scenes.py), Penumbra (through the add-on) against Cycles in
one run: per-sphere mean ratio and time at equal samples. Run by `make bench` with the bpy venv:

    PYTHONPATH=python .venv-bpy/bin/python benches/materials_cycles.py [SPP]
"""

import os
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path[:0] = [os.path.join(ROOT, "tests", "blender"), os.path.join(ROOT, "python"), ROOT]

import bpy  # noqa: E402,F401
import numpy as np  # noqa: E402

import blender_addon  # noqa: E402
import scenes  # noqa: E402


def main():
    spp = int(sys.argv[1]) if len(sys.argv) > 1 else 1024
    blender_addon.register()
    imgs, secs = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for engine in ("CYCLES", "PENUMBRA"):
            scenes.materials_scene(engine=engine, spp=spp)
            t0 = time.perf_counter()
            imgs[engine] = scenes.render_exr(os.path.join(tmp, f"{engine}.exr"))[..., :3]
            secs[engine] = time.perf_counter() - t0
    print(f"## materials scene, {scenes.MAT_SIZE}x{scenes.MAT_SIZE}, {spp} spp each "
          f"(Blender {bpy.app.version_string})\n")
    print(f"Time: Penumbra {secs['PENUMBRA']:.2f} s, Cycles {secs['CYCLES']:.2f} s "
          f"(Penumbra / Cycles = {secs['PENUMBRA'] / secs['CYCLES']:.2f}; wall time of the F12 render "
          "incl. export / sync)\n")
    print("| sphere | Penumbra mean (R G B) | Cycles mean | ratio (R G B) |")
    print("|---|---|---|---|")
    for name, m in scenes.sphere_masks().items():
        a, b = imgs["PENUMBRA"][m].mean(axis=0), imgs["CYCLES"][m].mean(axis=0)
        print(f"| {name} | {' '.join(f'{x:.4f}' for x in a)} | {' '.join(f'{x:.4f}' for x in b)} | "
              f"{' '.join(f'{x:.4f}' for x in a / b)} |")
    blender_addon.unregister()


if __name__ == "__main__":
    main()

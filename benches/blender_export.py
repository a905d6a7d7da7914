"""Scene transfer from Blender at scale (`make bench`): a 1.04M-triangle mesh (a UV sphere
under a level-3 Subdivision Surface modifier) and two linked duplicates (each evaluated on its
own because of the modifier, as in Cycles: 3.1M triangles) through the add-on's `bpy` and
`USD` routes. Prints a Markdown table: seconds, triangles/s, engine triangles.

    PYTHONPATH=python .venv-bpy/bin/python benches/blender_export.py [LEVELS]
"""

import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path[:0] = [os.path.join(ROOT, "tests", "blender"), os.path.join(ROOT, "python"), ROOT]

import bpy  # noqa: E402

import blender_addon  # noqa: E402
import scenes  # noqa: E402


def main():
    levels = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    blender_addon.register()
    from blender_addon import export_bpy, export_usd  # noqa: PLC0415

    scene = scenes.basic_scene(spp=1)
    bpy.ops.mesh.primitive_uv_sphere_add(segments=128, ring_count=64, radius=0.8, location=(0, 0, 1.5))
    big = bpy.context.active_object
    mod = big.modifiers.new("subsurf", "SUBSURF")
    mod.levels = mod.render_levels = levels
    for x in (-2.0, 2.0):
        dup = big.copy()  # a linked duplicate (same mesh data, its own modifier result)
        dup.location.x = x
        scene.collection.objects.link(dup)
    dg = bpy.context.evaluated_depsgraph_get()
    tris = sum(len(o.evaluated_get(dg).data.loop_triangles) if o.type == "MESH" else 0
               for o in (big,))
    rows = []
    for name, mod_ in (("bpy", export_bpy), ("USD", export_usd)):
        stats: dict = {}
        warnings: list = []
        dg = bpy.context.evaluated_depsgraph_get()
        t0 = time.perf_counter()
        ps = mod_.build_scene(dg, 64, 48, warnings.append, stats)
        secs = time.perf_counter() - t0
        info = ps.info()
        rows.append((name, secs, info))
    print(f"## Blender scene transfer, one {tris:,}-triangle mesh (subdivision level {levels}) shown "
          f"3 times + the test scene (Blender {bpy.app.version_string})\n")
    print("| route | seconds | engine meshes | engine instances | engine triangles | triangles/s |")
    print("|---|---:|---:|---:|---:|---:|")
    for name, secs, info in rows:
        print(f"| {name} | {secs:.2f} | {info.get('meshes')} | {info.get('instances')} | "
              f"{info.get('triangles'):,} | {info.get('triangles', 0) / secs / 1e6:.2f} M |")
    blender_addon.unregister()


if __name__ == "__main__":
    main()

"""Viewport benchmark (issue 17, `make bench`): the add-on's viewport path headless
(`SceneSync` + `ViewportSession` over a `penumbra.Session`) on the test scene plus a UV
sphere under a Subdivision Surface modifier (level 2: 262k triangles, level 3: 1.04M).
For each: the full export, the time from a restart to the first (coarse) frame — the
first restart (mesh BVHs built), after a view change (BVHs kept) and, for comparison, after
a view change with a new session (BVHs rebuilt, as every `penumbra.render` does) —, the
frames and samples of a 1 s refinement, and a transform edit of the big object (no mesh
exported again) with the restart after it. Region 640×360, `pt`, all cores.

    PYTHONPATH=python .venv-bpy/bin/python benches/viewport.py [LEVELS ...]
"""

import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path[:0] = [os.path.join(ROOT, "tests", "blender"), os.path.join(ROOT, "python"), ROOT]

import bpy  # noqa: E402

import blender_addon  # noqa: E402
import visibility_scenes as vs  # noqa: E402

W, H = 640, 360


def first_frame(session, target, cam_scene, cam, key):
    cam_scene.set_camera(cam)
    session.restart(target, (W, H), key, spp=4096)
    t0 = session.started_at
    while session.first_frame_at is None and session.error is None and time.perf_counter() - t0 < 60:
        time.sleep(0.0005)
    if session.error:
        raise RuntimeError(session.error)
    return session.first_frame_at - t0


def refine(session, seconds=1.0):
    """Seconds from the restart to the first full-resolution frame (None: not within
    ``seconds``), frames and samples per pixel of the image after ``seconds`` of rendering."""
    t0 = session.started_at
    n0 = session.frames
    full_at = None
    while time.perf_counter() - t0 < seconds:
        if full_at is None and session.frames >= n0 + 1 and len(session.reports) >= 1:
            full_at = time.perf_counter() - t0
        time.sleep(0.001)
    frames = session.frames - n0 + 1
    session.stop()
    full = [r for r in session.reports if r["size"] == [W, H]]
    return full_at, frames, (full[-1]["spp"] if full else 0)


def bench(levels):
    from blender_addon.export_bpy import camera_dict
    from blender_addon.viewport import SceneSync, ViewportSession
    import penumbra

    scene = vs.build("base", spp=8)
    bpy.ops.mesh.primitive_uv_sphere_add(segments=128, ring_count=64, radius=0.5, location=(0.9, 0.6, 0.5))
    big = bpy.context.active_object
    big.name = "big"
    mod = big.modifiers.new("subsurf", "SUBSURF")
    mod.levels = mod.render_levels = levels
    dg = bpy.context.evaluated_depsgraph_get()
    tris = len(big.evaluated_get(dg).data.loop_triangles)
    sync = SceneSync()
    t0 = time.perf_counter()
    sync.sync(dg, print)
    export = time.perf_counter() - t0
    cam = camera_dict(scene, scene.camera, W, H, 1.0, print)
    moved = dict(cam)
    m = [list(r) for r in cam["transform"]]
    m[0][3] += 0.05
    moved["transform"] = m
    vp = ViewportSession()
    row = {"triangles": tris, "export": export}
    row["first"] = first_frame(vp, sync.session, sync.scene, cam, "a")
    row["first_blas"] = vp.reports[0]["session"]["blas_seconds"]
    vp.stop()
    row["view"] = first_frame(vp, sync.session, sync.scene, moved, "b")
    row["view_blas_built"] = vp.reports[0]["session"]["blas_built"]
    row["view_build"] = vp.reports[0]["seconds"]["build"]
    row["full_frame"], row["frames_1s"], row["spp_1s"] = refine(vp)
    row["view_new_session"] = first_frame(vp, penumbra.Session(sync.scene), sync.scene, cam, "c")
    vp.stop()
    # a transform edit of the big object: incremental, then the restart
    handler = lambda sc, d: row.setdefault("sync", sync.sync(d, print))  # noqa: E731
    bpy.app.handlers.depsgraph_update_post.append(handler)
    exports = sync.exports
    t0 = time.perf_counter()
    big.location.x -= 0.3
    bpy.context.view_layer.update()
    row["edit_sync"] = time.perf_counter() - t0
    bpy.app.handlers.depsgraph_update_post.remove(handler)
    row["edit_exports"] = sync.exports - exports
    row["edit"] = first_frame(vp, sync.session, sync.scene, cam, "d")
    row["edit_blas_built"] = vp.reports[0]["session"]["blas_built"]
    vp.stop()
    return row


def main():
    levels = [int(a) for a in sys.argv[1:]] or [2, 3]
    blender_addon.register()
    rows = [bench(lv) for lv in levels]
    print(f"## Viewport, {W}x{H}, pt, {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} "
          f"(Blender {bpy.app.version_string}); "
          "milliseconds from a restart to the first (coarse) frame\n")
    print("| triangles | export s | first frame (BVHs built) | view change "
          "| view change, new session | full-res frame | 1 s: frames / spp "
          "| transform edit: sync, exports | restart after it |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        ff = "-" if r["full_frame"] is None else f"{r['full_frame'] * 1e3:.0f}"
        print(f"| {r['triangles']:,} | {r['export']:.2f} | {r['first'] * 1e3:.0f} "
              f"(BLAS {r['first_blas'] * 1e3:.0f}) "
              f"| {r['view'] * 1e3:.0f} (TLAS {r['view_build'] * 1e3:.1f}, BLAS built {r['view_blas_built']}) "
              f"| {r['view_new_session'] * 1e3:.0f} | {ff} | {r['frames_1s']} / {r['spp_1s']} | {r['edit_sync'] * 1e3:.1f} ms ({r['sync']}), "
              f"{r['edit_exports']} | {r['edit'] * 1e3:.0f} (BLAS built {r['edit_blas_built']}) |")
    blender_addon.unregister()


if __name__ == "__main__":
    main()

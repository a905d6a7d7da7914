"""Viewport rendering, engine side (bpy as a module has no GPU context, so ``view_draw``
itself cannot run here): incremental scene updates from depsgraph updates (a transform edit
re-renders without exporting meshes again: exports are counted), the progressive worker
(coarse first frame, restart latency), and the view camera from a 3D view's matrices."""

import time
from types import SimpleNamespace

import bpy
import numpy as np
import pytest

import visibility_scenes as vs


def _wait(session, frames=1, timeout=20):
    t0 = time.perf_counter()
    while session.running and session.frames < frames and time.perf_counter() - t0 < timeout:
        time.sleep(0.005)
    assert session.error is None, session.error


def _render(pscene, cam, spp=8, size=(32, 32)):
    import penumbra

    pscene.set_camera(cam)
    return penumbra.render(pscene, "pt", spp=spp, size=size, seed=1).image


@pytest.fixture
def synced(addon):
    from blender_addon.export_bpy import camera_dict
    from blender_addon.viewport import SceneSync

    scene = vs.build("base", spp=8)
    sync = SceneSync()
    assert sync.sync(bpy.context.evaluated_depsgraph_get(), print) == "full"
    results = []

    def handler(sc, dg):
        results.append(sync.sync(dg, print))

    bpy.app.handlers.depsgraph_update_post.append(handler)
    cam = camera_dict(scene, scene.camera, 32, 32, 1.0, print)
    yield sync, results, cam
    bpy.app.handlers.depsgraph_update_post.remove(handler)


def _fresh(cam):
    from blender_addon.viewport import SceneSync

    s = SceneSync()
    s.full(bpy.context.evaluated_depsgraph_get(), print)
    return s.scene


@pytest.mark.parametrize("edit", ["move", "light", "material"])
def test_edits_update_in_place(synced, edit):
    sync, results, cam = synced
    before = _render(sync.scene, cam)
    if edit == "move":
        bpy.data.objects["cube"].location.x += 0.4
    elif edit == "light":
        bpy.data.lights["lamp"].energy *= 3
        bpy.data.objects["lamp"].location.z -= 0.3
    else:
        bpy.data.materials["cube"].node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (
            0.1, 0.3, 0.9, 1.0)
    bpy.context.view_layer.update()
    assert results and results[-1] == "incremental", results
    assert sync.exports == 1  # no mesh exported again
    after = _render(sync.scene, cam)
    assert np.abs(after - before).max() > 0.01
    np.testing.assert_allclose(after, _render(_fresh(cam), cam), rtol=1e-5, atol=1e-6)


def test_geometry_edit_exports_again(synced):
    sync, results, _ = synced
    cube = bpy.data.objects["cube"]
    cube.modifiers.new("bevel", "BEVEL")
    bpy.context.view_layer.update()
    assert results[-1] == "full" and sync.exports == 2


def test_progressive_worker_coarse_frame_and_fast_restart(synced):
    from blender_addon.viewport import ViewportSession

    sync, _, cam = synced
    sync.scene.set_camera(cam)
    session = ViewportSession()
    size = (64, 48)
    session.restart(sync.session, size, "a", spp=4096)
    t0 = time.perf_counter()
    while session.frames < 2 and time.perf_counter() - t0 < 20:
        time.sleep(0.005)
    assert session.frames >= 2 and session.image().shape == (48, 64, 4)
    waited = session.stop()
    assert waited < 0.1, waited  # a view change restarts within 100 ms
    assert not session.finished
    # a short render runs to the end and equals the same render done directly
    session.restart(sync.session, size, "b", spp=4, seed=1)
    while session.running:
        time.sleep(0.01)
    assert session.finished and session.error is None
    import penumbra

    fresh = penumbra.Session(sync.scene).render("pt", spp=4, size=size, seed=1).image
    np.testing.assert_allclose(session.image(), fresh, rtol=1e-6)


def _moved(cam, dx):
    m = [list(r) for r in cam["transform"]]
    m[0][3] += dx
    return dict(cam, transform=m)


def test_view_change_restarts_without_building_mesh_bvhs(synced):
    """A view change restarts from the kept session: no mesh BVH built, no export, the coarse
    frame first (counted by reports and frames, not by time)."""
    from blender_addon.viewport import ViewportSession, coarse_divider

    import penumbra

    sync, _, cam = synced
    vp = ViewportSession()
    size = (320, 180)
    assert coarse_divider(*size) == 4 and coarse_divider(640, 360) == 8 and coarse_divider(64, 48) == 1
    sync.scene.set_camera(cam)
    vp.restart(sync.session, size, "a", spp=2)
    _wait(vp, frames=99)
    assert vp.finished
    first = [r["session"]["blas_built"] for r in vp.reports]
    assert first[0] == sync.scene.info()["meshes"] and first[1:] == [0]
    assert [r["size"] for r in vp.reports] == [[80, 45], [320, 180]]  # coarse, then full
    sync.scene.set_camera(_moved(cam, 0.1))
    vp.restart(sync.session, size, "b", spp=2)
    _wait(vp, frames=99)
    assert vp.finished and [r["session"]["blas_built"] for r in vp.reports] == [0, 0]
    assert sync.exports == 1 and isinstance(sync.session, penumbra.Session)
    # Viewport > Pixel Size 2: the full frames at half the resolution, drawn at the region's
    vp.restart(sync.session, size, "c", spp=1, pixel_size=2)
    _wait(vp, frames=99)
    assert [r["size"] for r in vp.reports] == [[40, 22], [160, 90]]
    assert vp.image().shape == (180, 320, 4)


def test_ic_keeps_its_cache_while_the_view_is_unchanged(synced):
    from blender_addon.viewport import ViewportSession

    sync, _, cam = synced
    sync.scene.set_camera(cam)
    vp = ViewportSession()
    stats = []
    for key in ("a", "b"):  # the same view twice (a redraw restart), then a scene edit
        vp.restart(sync.session, (64, 48), key, method="ic", spp=1, settings={"rays": 64})
        _wait(vp, frames=99)
        stats.append(vp.reports[-1]["method_stats"])
    assert stats[0]["fill"][0]["computed"] > 0 and stats[0]["kept_records"] == 0
    assert stats[1]["fill"][0]["computed"] == 0 and stats[1]["kept_records"] == stats[0]["records"][0]
    bpy.data.objects["cube"].location.x += 0.2
    bpy.context.view_layer.update()
    vp.restart(sync.session, (64, 48), "c", method="ic", spp=1, settings={"rays": 64})
    _wait(vp, frames=99)
    assert vp.reports[-1]["method_stats"]["kept_records"] == 0


def test_vpl_renders_progressively_in_the_viewport(synced):
    from blender_addon.viewport import ViewportSession

    sync, _, cam = synced
    sync.scene.set_camera(cam)
    vp = ViewportSession()
    vp.restart(sync.session, (48, 32), "a", method="vpl", spp=4096, settings={"vpls": 16})
    _wait(vp, frames=3)
    assert vp.frames >= 3
    vp.stop()
    assert vp.reports[-1]["method"] == "vpl" and vp.reports[-1]["cancelled"] is True
    assert np.isfinite(vp.image()).all() and vp.image()[..., :3].mean() > 0


def test_view_camera_matches_the_scene_camera(synced):
    from blender_addon.viewport import view_camera

    sync, _, cam = synced
    scene = bpy.context.scene
    co = scene.camera
    dg = bpy.context.evaluated_depsgraph_get()
    r3d = SimpleNamespace(view_matrix=co.matrix_world.inverted(),
                          window_matrix=co.calc_matrix_camera(dg, x=32, y=32), is_perspective=True)
    a = _render(sync.scene, view_camera(r3d, 32, 32), spp=16)
    b = _render(sync.scene, cam, spp=16)
    assert abs(a[..., :3].mean() / b[..., :3].mean() - 1) < 0.01
    assert np.corrcoef(a[..., 0].ravel(), b[..., 0].ravel())[0, 1] > 0.99


def test_view_update_and_view_draw_drive_the_session(addon, monkeypatch):
    """The RenderEngine methods on a stand-in engine (no GPU here): view_update exports once,
    view_draw starts the render, draws frames as they come, restarts when the view moves."""
    from blender_addon import engine, viewport

    scene = vs.build("base", spp=8)
    scene.penumbra.preview_samples = 2
    drawn = []
    monkeypatch.setattr(viewport, "draw_image", lambda eng, sc, img, w, h: drawn.append(img.shape))
    redraws = []
    fake = SimpleNamespace(tag_redraw=lambda: redraws.append(1), update_stats=lambda a, b: None)
    co = scene.camera
    dg = bpy.context.evaluated_depsgraph_get()

    def ctx(cam_obj):
        r3d = SimpleNamespace(view_matrix=cam_obj.matrix_world.inverted(),
                              window_matrix=cam_obj.calc_matrix_camera(dg, x=40, y=30), is_perspective=True)
        return SimpleNamespace(region=SimpleNamespace(width=40, height=30), region_data=r3d)

    engine.PenumbraRenderEngine.view_update(fake, None, dg)
    assert fake._sync.exports == 1
    engine.PenumbraRenderEngine.view_draw(fake, ctx(co), dg)
    key = fake._session.key
    t0 = time.perf_counter()
    while fake._session.running and time.perf_counter() - t0 < 20:
        time.sleep(0.01)
    engine.PenumbraRenderEngine.view_draw(fake, ctx(co), dg)
    assert fake._session.key == key and fake._session.finished
    assert drawn and drawn[-1] == (30, 40, 4)
    co.location.x += 0.5  # the view moves: a new render
    bpy.context.view_layer.update()
    engine.PenumbraRenderEngine.view_draw(fake, ctx(co), dg)
    assert fake._session.key != key
    fake._session.stop()
    assert fake._sync.exports == 1

"""The Penumbra add-on inside bpy: F12 renders, crops, both scene transfers, warnings, cancel."""

import json
import time

import bpy
import numpy as np
import pytest

import scenes
from scenes import H, W


def report():
    return json.loads(bpy.context.scene.penumbra.last_report)


def test_engine_registered(addon):
    s = scenes.basic_scene()
    assert s.render.engine == "PENUMBRA"
    # per-method settings come from penumbra.methods()
    import penumbra

    for m in penumbra.methods():
        if m["built"]:
            group = getattr(s.penumbra, m["id"])
            for p in m["params"]:
                got = getattr(group, p["name"])
                if p["type"] == "float":  # Blender's FloatProperty is single precision
                    assert got == pytest.approx(p["default"], rel=1e-6), (m["id"], p["name"])
                else:
                    assert got == p["default"], (m["id"], p["name"])
                rna = group.bl_rna.properties[p["name"]]
                assert rna.description == p["doc"]
                if p["type"] == "choice":  # a menu of the names, numbered by index
                    assert rna.type == "ENUM", (m["id"], p["name"])
                    items = list(rna.enum_items)
                    assert [i.identifier for i in items] == p["choices"]
                    assert [i.value for i in items] == list(range(len(p["choices"])))
                    assert [i.description for i in items] == [d or n for n, d in zip(p["choices"],
                                                                                      p["choice_docs"])]
        else:
            assert not hasattr(s.penumbra, m["id"])


def test_choice_menus_reach_the_engine_by_name(addon, tmp_path):
    from blender_addon import props

    s = scenes.basic_scene(spp=1)
    s.penumbra.method = "ic"
    assert props.settings_for(s)["secondary"] == "path" and props.settings_for(s)["radius"] == "harmonic"
    s.penumbra.ic.secondary = "direct"
    s.penumbra.ic.radius = "minimum"
    assert props.settings_for(s)["secondary"] == "direct" and props.settings_for(s)["radius"] == "minimum"
    with pytest.raises(TypeError):
        s.penumbra.ic.secondary = "radiosity"
    s.penumbra.method = "pm"
    s.penumbra.pm.kernel = "cone"
    s.penumbra.pm.photons = 2000
    s.penumbra.pm.caustic_photons = 0
    s.penumbra.pm.gather_rays = 1
    scenes.render_png(tmp_path / "pm.png")
    r = report()
    assert r["method"] == "pm" and r["settings"]["kernel"] == "cone"


def test_render_not_black(addon, tmp_path):
    scenes.basic_scene()
    t = time.perf_counter()
    img = scenes.render_png(tmp_path / "a.png")
    print(f"render 32x24 16 spp: {time.perf_counter() - t:.3f} s")
    assert img.shape[:2] == (H, W)
    assert img[..., :3].mean() > 0.05
    assert img[..., :3].std() > 0.01  # an image, not a flat colour
    r = report()
    assert r["method"] == "pt" and not r["cancelled"]
    assert r["blender"]["instances"] == 2 and r["blender"]["lights"] == 2
    assert r["blender"]["tiles"] >= 1


def test_percentage(addon, tmp_path):
    s = scenes.basic_scene()
    s.render.resolution_percentage = 50
    img = scenes.render_png(tmp_path / "half.png")
    assert img.shape[:2] == (H // 2, W // 2)


@pytest.mark.parametrize("crop_to_border", [True, False])
def test_border(addon, tmp_path, crop_to_border):
    s = scenes.basic_scene()
    full = scenes.render_png(tmp_path / "full.png")
    r = s.render
    r.use_border, r.use_crop_to_border = True, crop_to_border
    r.border_min_x, r.border_max_x, r.border_min_y, r.border_max_y = 0.25, 0.75, 0.25, 0.75
    img = scenes.render_png(tmp_path / "crop.png")
    x0, x1, y0, y1 = int(0.25 * W), int(0.75 * W), int(0.25 * H), int(0.75 * H)
    region = full[H - y1:H - y0, x0:x1, :3]  # border y is from the bottom
    if crop_to_border:
        assert img.shape[:2] == (y1 - y0, x1 - x0)
        got = img[..., :3]
    else:
        assert img.shape[:2] == (H, W)
        got = img[H - y1:H - y0, x0:x1, :3]
    np.testing.assert_allclose(got, region, atol=2e-3)


def test_bpy_and_usd_agree(addon, tmp_path):
    s = scenes.basic_scene(spp=64)
    a = scenes.render_png(tmp_path / "bpy.png")[..., :3]
    ta = report()["blender"]["export_seconds"]
    s.penumbra.transfer = "USD"
    b = scenes.render_png(tmp_path / "usd.png")[..., :3]
    tb = report()["blender"]["export_seconds"]
    ma, mb = a.mean(), b.mean()
    print(f"mean bpy {ma:.5f} usd {mb:.5f} ratio {mb / ma:.4f}; export bpy {ta * 1e3:.1f} ms usd {tb * 1e3:.1f} ms")
    assert abs(mb / ma - 1) < 0.03
    for c in range(3):
        assert abs(b[..., c].mean() / a[..., c].mean() - 1) < 0.03


def test_unsupported_shader_warns_once(addon, tmp_path):
    scenes.basic_scene()
    mat = bpy.data.materials["red"]
    nt = mat.node_tree
    toon = nt.nodes.new("ShaderNodeBsdfToon")
    nt.links.new(toon.outputs[0], nt.nodes["Material Output"].inputs["Surface"])
    img = scenes.render_png(tmp_path / "toon.png")
    assert img[..., :3].mean() > 0.05
    warnings = [w for w in report()["blender"]["warnings"] if "'red'" in w]
    assert len(warnings) == 1, report()["blender"]["warnings"]
    assert not [w for w in report()["blender"]["warnings"] if "'floor'" in w]


def test_materials_lights_camera_variety(addon, tmp_path):
    """Every supported node / light / camera kind renders without a warning about itself."""
    import math

    s = scenes.basic_scene()
    nt = bpy.data.materials["red"].node_tree
    out = nt.nodes["Material Output"]
    mix = nt.nodes.new("ShaderNodeMixShader")
    glass = nt.nodes.new("ShaderNodeBsdfGlass")
    nt.links.new(nt.nodes["Principled BSDF"].outputs[0], mix.inputs[1])
    nt.links.new(glass.outputs[0], mix.inputs[2])
    nt.links.new(mix.outputs[0], out.inputs["Surface"])
    for shape in ("SQUARE", "RECTANGLE", "DISK", "ELLIPSE"):
        ld = bpy.data.lights.new(shape, "AREA")
        ld.shape, ld.energy, ld.size, ld.size_y = shape, 50, 0.5, 0.5
        o = bpy.data.objects.new(shape, ld)
        o.location = (0, -1, 2.5)
        s.collection.objects.link(o)
    sp = bpy.data.lights.new("spot", "SPOT")
    sp.energy, sp.spot_size, sp.spot_blend = 300, math.radians(60), 0.2
    o = bpy.data.objects.new("spot", sp)
    o.location = (-2, -2, 3)
    scenes.look_at(o, (0, 0, 0))
    s.collection.objects.link(o)
    cam = s.camera.data
    cam.dof.use_dof, cam.dof.aperture_fstop, cam.dof.focus_object = True, 2.8, bpy.data.objects["Cube"]
    cam.shift_x = 0.1
    img = scenes.render_png(tmp_path / "v.png")
    assert img[..., :3].mean() > 0.05
    r = report()
    assert r["blender"]["lights"] == 2 + 4 + 1
    # a real mix now (penumbra.closures): nothing to warn about
    assert not any("Mix Shader" in w for w in r["blender"]["warnings"]), r["blender"]["warnings"]
    cam.type, cam.ortho_scale = "ORTHO", 8.0
    img = scenes.render_png(tmp_path / "o.png")
    assert img[..., :3].mean() > 0.05


def test_instances_share_one_mesh(addon, tmp_path):
    s = scenes.basic_scene()
    cube = bpy.data.objects["Cube"]
    for i in range(3):
        o = cube.copy()  # a linked duplicate: same mesh data
        o.location = (1.5 * (i - 1), 1.5, 0.5)
        s.collection.objects.link(o)
    scenes.render_png(tmp_path / "inst.png")
    b = report()["blender"]
    assert b["instances"] == 5 and b["meshes"] == 2, b


def test_cancel(addon, tmp_path, monkeypatch):
    from blender_addon import engine

    s = scenes.basic_scene(spp=2000)  # about 10 s uncancelled
    s.render.resolution_x, s.render.resolution_y = 128, 96
    polls = [0]

    def test_break(self):
        polls[0] += 1
        return polls[0] > 15  # past the export's polls (one per object instance)

    monkeypatch.setattr(engine, "test_break", test_break)
    t = time.perf_counter()
    img = scenes.render_png(tmp_path / "cancel.png")
    dt = time.perf_counter() - t
    print(f"cancelled after {dt:.2f} s, {polls[0]} polls")
    assert img.shape[:2] == (96, 128)
    assert report()["cancelled"] is True
    assert polls[0] > 15
    assert dt < 3
    assert img[..., :3].mean() > 0.01  # what was rendered before the cancel is kept


def test_no_camera_reports_error(addon, tmp_path):
    s = scenes.basic_scene()
    bpy.data.objects.remove(s.camera)
    # Blender itself refuses to render without a camera; it must not crash.
    with pytest.raises(RuntimeError):
        scenes.render_png(tmp_path / "nocam.png")


def test_auto_method(addon, tmp_path):
    s = scenes.basic_scene(spp=4)
    s.penumbra.method = "auto"
    img = scenes.render_png(tmp_path / "auto.png")
    assert img[..., :3].mean() > 0.02
    import json

    rep = json.loads(s.penumbra.last_report)
    assert rep["method"] == "pt" and "why" in rep["auto"]


def test_persistent_data_reuses_the_scene(addon, tmp_path):
    """Render ▸ Persistent Data: an unchanged scene is not exported again (same image); moving an
    object re-exports it (different image)."""
    import json

    import bpy

    s = scenes.basic_scene(spp=4)
    s.render.use_persistent_data = True
    imgs, reps = [], []
    for k in range(5):
        if k == 2:
            bpy.data.objects["Cube"].location.x += 0.7
        if k == 4:
            bpy.data.materials["red"].node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (
                0.1, 0.2, 0.9, 1.0)
        imgs.append(scenes.render_png(tmp_path / f"p{k}.png"))
        reps.append(json.loads(s.penumbra.last_report)["blender"])
    assert [bool(r.get("reused")) for r in reps] == [False, True, False, True, False]
    assert (imgs[0] == imgs[1]).all() and (imgs[2] == imgs[3]).all()
    assert abs(imgs[2] - imgs[1]).mean() > 1e-3 and abs(imgs[4] - imgs[3]).mean() > 1e-3
    s.render.use_persistent_data = False


def test_mlt_renders_from_its_panel_settings(addon, tmp_path):
    """mlt (menu `mutation`, ints, floats from the generated panel) renders through F12."""
    s = scenes.basic_scene(spp=4)
    s.penumbra.method = "mlt"
    s.penumbra.mlt.mutation = "pssmlt"
    s.penumbra.mlt.bootstrap = 2000
    s.penumbra.mlt.chains = 50
    img = scenes.render_png(tmp_path / "mlt.png")
    assert img[..., :3].mean() > 0.02
    r = report()
    assert r["method"] == "mlt" and r["settings"]["mutation"] == "pssmlt" and r["settings"]["chains"] == 50
    assert r["method_stats"]["b"] > 0 and r["method_stats"]["mutations_per_pixel"] == 4

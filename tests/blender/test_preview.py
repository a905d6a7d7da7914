"""Material, light and world previews (``bl_use_preview``): Blender's preview scene rendered by
the engine. ``wm.previews_ensure`` renders them synchronously in background mode."""

import bpy
import numpy as np

import scenes


def test_material_previews_of_the_materials_scene(addon):
    scenes.materials_scene(engine="PENUMBRA", spp=4)
    ld = bpy.data.lights.new("lamp", "AREA")
    bpy.context.scene.collection.objects.link(bpy.data.objects.new("lamp", ld))
    assert "FINISHED" in bpy.ops.wm.previews_ensure()
    names = [m[0] for m in scenes.MATERIALS] + ["floor"]
    for name in names:
        p = bpy.data.materials[name].preview
        assert p is not None and tuple(p.image_size) == (128, 128), name
        px = np.array(p.image_pixels_float[:], dtype=np.float32).reshape(128, 128, 4)
        assert np.isfinite(px).all(), name
        rgb = px[..., :3]
        # the preview sphere in the middle differs from the corners (something was rendered)
        assert rgb.mean() > 0.02 and np.abs(rgb[48:80, 48:80].mean() - rgb[:16, :16].mean()) > 0.01, name
    diffuse = np.array(bpy.data.materials["diffuse"].preview.image_pixels_float[:]).reshape(128, 128, 4)
    centre = diffuse[56:72, 56:72, :3].mean(axis=(0, 1))
    assert centre[0] > centre[2], centre  # its reddish base colour (0.8, 0.3, 0.2) shows


def test_light_and_world_previews_are_rendered_by_the_engine(addon, monkeypatch):
    import visibility_scenes as vs
    from blender_addon import engine

    vs.build("base", spp=4)
    calls = []
    real = engine.penumbra.render

    def counting(*a, **k):
        calls.append(k.get("spp"))
        return real(*a, **k)

    monkeypatch.setattr(engine.penumbra, "render", counting)
    assert "FINISHED" in bpy.ops.wm.previews_ensure()
    things = list(bpy.data.materials) + list(bpy.data.lights) + list(bpy.data.worlds)
    assert len(calls) >= len(things), (len(calls), [t.name for t in things])
    assert set(calls) == {engine.PREVIEW_SPP}
    for t in things:
        px = np.array(t.preview.image_pixels_float[:], dtype=np.float32)
        assert px.size == 128 * 128 * 4 and np.isfinite(px).all() and px.max() > 0, t.name

"""Alpha cut-outs from Blender: Principled Alpha (constant, or an Image Texture's Alpha) lets
the sky through as Cycles does."""

import math

import bpy
import numpy as np
import pytest

import scenes


def cutout_scene(engine, alpha=None, spp=64):
    """A black Principled plane seen from above by an orthographic camera, a white sky of
    strength 1 behind it; Alpha constant or from a 2 x 1 image whose alpha is [1, 0]."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    bpy.ops.mesh.primitive_plane_add(size=2, location=(0, 0, 0))
    plane = bpy.context.active_object
    mat = bpy.data.materials.new("leaf")
    if bpy.app.version < (5, 0, 0):
        mat.use_nodes = True
    nt = mat.node_tree
    b = nt.nodes["Principled BSDF"]
    b.inputs["Base Color"].default_value = (0, 0, 0, 1)
    b.inputs["Roughness"].default_value = 1.0
    b.inputs["Specular IOR Level"].default_value = 0.0
    if alpha is None:
        img = bpy.data.images.new("mask", 2, 1, alpha=True, float_buffer=True)
        img.pixels.foreach_set(np.array([1, 1, 1, 1, 1, 1, 1, 0], dtype=np.float32))
        img.pack()
        tex = nt.nodes.new("ShaderNodeTexImage")
        tex.image = img
        tex.extension = "EXTEND"
        nt.links.new(tex.outputs["Alpha"], b.inputs["Alpha"])
    else:
        b.inputs["Alpha"].default_value = alpha
    plane.data.materials.append(mat)
    cd = bpy.data.cameras.new("cam")
    cd.type = "ORTHO"
    cd.ortho_scale = 2.0
    co = bpy.data.objects.new("cam", cd)
    co.location = (0, 0, 3)
    scene.collection.objects.link(co)
    scene.camera = co
    w = bpy.data.worlds.new("sky")
    if bpy.app.version < (5, 0, 0):
        w.use_nodes = True
    w.node_tree.nodes["Background"].inputs["Color"].default_value = (1, 1, 1, 1)
    scene.world = w
    r = scene.render
    r.engine = engine
    r.resolution_x = r.resolution_y = 32
    r.image_settings.file_format = "OPEN_EXR"
    r.image_settings.color_depth = "32"
    if engine == "PENUMBRA":
        scene.penumbra.method = "pt"
        scene.penumbra.samples = spp
        scene.penumbra.pixel_filter = "BOX"
        scene.render.filter_size = 1.0
    else:
        scene.cycles.samples = spp
        scene.cycles.use_denoising = False
        scene.cycles.pixel_filter_type = "BOX"
        scene.cycles.filter_width = 1.0
    return scene


@pytest.mark.parametrize("alpha", [0.3, None])
def test_cutout_matches_cycles(addon, tmp_path, alpha):
    """Image mean (the sky seen through the plane): within 0.02 of Cycles (each 32x32x64
    Bernoulli estimate has standard error ≈ 0.004); with the [1, 0] mask the left columns are
    opaque black and the right ones sky."""
    means = {}
    imgs = {}
    for engine in ("PENUMBRA", "CYCLES"):
        cutout_scene(engine, alpha)
        img = scenes.render_exr(tmp_path / f"{engine}.exr")[..., :3]
        means[engine], imgs[engine] = float(img.mean()), img
    assert abs(means["PENUMBRA"] - means["CYCLES"]) < 0.02, means
    if alpha is not None:
        assert abs(means["PENUMBRA"] - (1 - alpha)) < 0.02, means
    else:
        ours = imgs["PENUMBRA"]
        assert ours[:, :6].mean() < 0.02 and ours[:, -6:].mean() > 0.98
        assert math.isclose(means["PENUMBRA"], 0.5, abs_tol=0.03)


def test_roughness_texture_equals_constant(addon, tmp_path):
    """Principled Roughness from a 1 x 1 Non-Color image of 0.25 renders exactly like Roughness
    0.25 (0.25 is one of the 65 prebuilt levels)."""
    imgs = []
    for textured in (False, True):
        scenes.basic_scene(spp=8)
        mat = bpy.data.materials["red"]
        b = mat.node_tree.nodes["Principled BSDF"]
        b.inputs["Metallic"].default_value = 1.0
        if textured:
            img = bpy.data.images.new("rough", 1, 1, float_buffer=True)
            img.colorspace_settings.name = "Non-Color"
            img.pixels.foreach_set(np.array([0.25, 0.25, 0.25, 1.0], dtype=np.float32))
            img.pack()
            tex = mat.node_tree.nodes.new("ShaderNodeTexImage")
            tex.image = img
            mat.node_tree.links.new(tex.outputs["Color"], b.inputs["Roughness"])
            b.inputs["Roughness"].default_value = 0.9
        else:
            b.inputs["Roughness"].default_value = 0.25
        imgs.append(scenes.render_png(tmp_path / f"r{textured}.png"))
    assert (imgs[0] == imgs[1]).all()

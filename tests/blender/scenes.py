"""Scenes built by script for the add-on tests, and a PNG reader."""

from __future__ import annotations

import math
import os

import bpy
import numpy as np
from mathutils import Vector

W, H = 32, 24


def look_at(obj, target):
    d = Vector(target) - obj.location
    obj.rotation_euler = d.to_track_quat("-Z", "Y").to_euler()


def principled(name, color=(0.8, 0.3, 0.2), roughness=0.5):
    mat = bpy.data.materials.new(name)
    if bpy.app.version < (5, 0, 0):
        mat.use_nodes = True
    bsdf = mat.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (*color, 1.0)
    bsdf.inputs["Roughness"].default_value = roughness
    return mat


def basic_scene(sun=True, world=0.05, engine="PENUMBRA", spp=16, reset=True):
    """A plane, a cube, a point light, a sun (optional), a camera; Principled materials.
    ``reset``: start from empty factory settings (this also disables installed extensions)."""
    if reset:
        bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    bpy.ops.mesh.primitive_plane_add(size=6, location=(0, 0, 0))
    plane = bpy.context.active_object
    plane.data.materials.append(principled("floor", (0.7, 0.7, 0.7), 0.8))
    bpy.ops.mesh.primitive_cube_add(size=1, location=(0, 0, 0.5))
    cube = bpy.context.active_object
    cube.data.materials.append(principled("red", (0.8, 0.2, 0.1), 0.4))
    ld = bpy.data.lights.new("point", "POINT")
    ld.energy = 800.0
    ld.shadow_soft_size = 0.0
    lo = bpy.data.objects.new("point", ld)
    lo.location = (2.0, -2.0, 3.0)
    scene.collection.objects.link(lo)
    if sun:
        sd = bpy.data.lights.new("sun", "SUN")
        sd.energy = 2.0
        sd.angle = math.radians(1.0)
        so = bpy.data.objects.new("sun", sd)
        so.rotation_euler = (math.radians(40), 0, math.radians(30))
        scene.collection.objects.link(so)
    cd = bpy.data.cameras.new("cam")
    cd.lens = 35
    co = bpy.data.objects.new("cam", cd)
    co.location = (5.0, -5.0, 4.0)
    scene.collection.objects.link(co)
    look_at(co, (0, 0, 0.3))
    scene.camera = co
    if world is not None:
        w = bpy.data.worlds.new("world")
        if bpy.app.version < (5, 0, 0):
            w.use_nodes = True
        bg = w.node_tree.nodes["Background"]
        bg.inputs["Color"].default_value = (1, 1, 1, 1)
        bg.inputs["Strength"].default_value = world
        scene.world = w
    r = scene.render
    r.engine = engine
    r.resolution_x, r.resolution_y, r.resolution_percentage = W, H, 100
    r.image_settings.file_format = "PNG"
    r.image_settings.color_mode = "RGB"
    r.image_settings.color_depth = "16"
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    if engine == "PENUMBRA":
        scene.penumbra.method = "pt"
        scene.penumbra.samples = spp
    return scene


def render_png(path):
    scene = bpy.context.scene
    scene.render.filepath = os.fspath(path)
    bpy.ops.render.render(write_still=True)
    return read_png(path)


def read_png(path) -> np.ndarray:
    """float [H, W, C] display-referred values in [0, 1], top row first."""
    img = bpy.data.images.load(os.fspath(path), check_existing=False)
    try:
        w, h = img.size
        c = img.channels
        buf = np.empty(w * h * c, dtype=np.float32)
        img.pixels.foreach_get(buf)
        return buf.reshape(h, w, c)[::-1].copy()
    finally:
        bpy.data.images.remove(img)


# -- the `materials` scene: a 3 x 2 grid of spheres under a constant sky ------------------------

#: (name, kind, settings) row by row, top row first (as the image shows them).
MATERIALS = [
    ("diffuse", "diffuse", {"color": (0.8, 0.3, 0.2)}),
    ("rough_metal", "principled", {"color": (0.9, 0.6, 0.3), "metallic": 1.0, "roughness": 0.3}),
    ("smooth_metal", "principled", {"color": (0.9, 0.9, 0.9), "metallic": 1.0, "roughness": 0.02}),
    ("rough_glass", "principled", {"color": (1.0, 1.0, 1.0), "transmission": 1.0, "roughness": 0.2, "ior": 1.45}),
    ("smooth_glass", "glass", {"color": (1.0, 1.0, 1.0), "ior": 1.5}),
    ("principled_default", "principled", {}),
]
MAT_SIZE = 64  # image is MAT_SIZE x MAT_SIZE
MAT_VIEW = 3.2  # orthographic scale (metres across)
MAT_RADIUS = 0.42
MAT_CENTERS = [(-1.0, 0.5), (0.0, 0.5), (1.0, 0.5), (-1.0, -0.5), (0.0, -0.5), (1.0, -0.5)]  # (x, z)


def _material(name, kind, p):
    mat = bpy.data.materials.new(name)
    if bpy.app.version < (5, 0, 0):
        mat.use_nodes = True
    nt = mat.node_tree
    out = nt.nodes["Material Output"]
    if kind == "principled":
        b = nt.nodes["Principled BSDF"]
        if "color" in p:
            b.inputs["Base Color"].default_value = (*p["color"], 1.0)
        for key, sock in (("metallic", "Metallic"), ("roughness", "Roughness"), ("ior", "IOR"),
                          ("transmission", "Transmission Weight")):
            if key in p:
                b.inputs[sock].default_value = p[key]
        return mat
    nt.nodes.remove(nt.nodes["Principled BSDF"])
    if kind == "diffuse":
        b = nt.nodes.new("ShaderNodeBsdfDiffuse")
        b.inputs["Color"].default_value = (*p["color"], 1.0)
    else:
        b = nt.nodes.new("ShaderNodeBsdfGlass")
        b.inputs["Color"].default_value = (*p["color"], 1.0)
        b.inputs["IOR"].default_value = p["ior"]
        b.inputs["Roughness"].default_value = 0.0
    nt.links.new(b.outputs["BSDF"], out.inputs["Surface"])
    return mat


def materials_scene(engine="PENUMBRA", spp=256):
    """Six spheres (diffuse, rough/smooth metal, rough/smooth glass, Principled defaults) in a
    3 x 2 grid facing an orthographic camera, a grey floor below them (seen only in their
    reflections and refractions) and a constant white sky of strength 1 as the only light."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    for (name, kind, p), (x, z) in zip(MATERIALS, MAT_CENTERS):
        bpy.ops.mesh.primitive_uv_sphere_add(segments=96, ring_count=48, radius=MAT_RADIUS, location=(x, 0.0, z))
        ob = bpy.context.active_object
        ob.name = name
        bpy.ops.object.shade_smooth()
        ob.data.materials.append(_material(name, kind, p))
    bpy.ops.mesh.primitive_plane_add(size=40, location=(0, 0, -0.95))
    floor = bpy.context.active_object
    floor.name = "floor"
    floor.data.materials.append(_material("floor", "diffuse", {"color": (0.3, 0.3, 0.3)}))
    cd = bpy.data.cameras.new("cam")
    cd.type = "ORTHO"
    cd.ortho_scale = MAT_VIEW
    co = bpy.data.objects.new("cam", cd)
    co.location = (0.0, -10.0, 0.0)
    co.rotation_euler = (math.radians(90), 0.0, 0.0)
    scene.collection.objects.link(co)
    scene.camera = co
    white_sky(scene, 1.0)
    r = scene.render
    r.engine = engine
    r.resolution_x = r.resolution_y = MAT_SIZE
    r.resolution_percentage = 100
    exr_output(r)
    if engine == "PENUMBRA":
        scene.penumbra.method = "pt"
        scene.penumbra.samples = spp
        scene.penumbra.pixel_filter = "BOX"
        scene.render.filter_size = 1.0
    else:
        c = scene.cycles
        c.device = "CPU"
        c.samples = spp
        c.use_adaptive_sampling = False
        c.use_denoising = False
        c.max_bounces = c.diffuse_bounces = c.glossy_bounces = c.transmission_bounces = 64
        c.transparent_max_bounces = 64
        c.volume_bounces = 0
        c.sample_clamp_direct = c.sample_clamp_indirect = 0.0
        c.blur_glossy = 0.0
        c.caustics_reflective = c.caustics_refractive = True
        c.pixel_filter_type = "BOX"
        c.filter_width = 1.0
        c.seed = 1
        c.use_light_tree = True
    return scene


def sphere_masks(shrink=0.8):
    """{material name: bool [H, W]}: pixels whose centre lies within shrink·r of a sphere's centre."""
    px = (np.arange(MAT_SIZE) + 0.5) / MAT_SIZE * MAT_VIEW - MAT_VIEW / 2  # x of column centres
    pz = MAT_VIEW / 2 - (np.arange(MAT_SIZE) + 0.5) / MAT_SIZE * MAT_VIEW  # z of row centres (top first)
    X, Z = np.meshgrid(px, pz)
    return {name: (X - x) ** 2 + (Z - z) ** 2 < (shrink * MAT_RADIUS) ** 2
            for (name, _, _), (x, z) in zip(MATERIALS, MAT_CENTERS)}


def render_exr(path) -> np.ndarray:
    """Render the current scene to a 32-bit EXR and read it back (f32 [H, W, 4], top row first)."""
    import penumbra

    scene = bpy.context.scene
    scene.render.filepath = os.fspath(path)
    bpy.ops.render.render(write_still=True)
    return penumbra.read_exr(os.fspath(path))


def white_sky(scene, strength: float):
    """A constant white world of `strength` (Blender's Background node)."""
    w = bpy.data.worlds.new("sky")
    if bpy.app.version < (5, 0, 0):
        w.use_nodes = True
    bg = w.node_tree.nodes["Background"]
    bg.inputs["Color"].default_value = (1, 1, 1, 1)
    bg.inputs["Strength"].default_value = strength
    scene.world = w


def exr_output(r):
    """Render settings `r` writing 32-bit RGBA OpenEXR (ZIP)."""
    r.image_settings.file_format = "OPEN_EXR"
    r.image_settings.color_depth = "32"
    r.image_settings.color_mode = "RGBA"
    r.image_settings.exr_codec = "ZIP"


def ortho_top_camera(scene):
    """An orthographic camera 2.2 m wide looking down from 3 m (the region-mean comparisons'
    view)."""
    cd = bpy.data.cameras.new("cam")
    cd.type = "ORTHO"
    cd.ortho_scale = 2.2
    co = bpy.data.objects.new("cam", cd)
    co.location = (0, 0, 3)
    scene.collection.objects.link(co)
    scene.camera = co


def comparison_render(scene, engine: str, n: int, spp: int, seed=None):
    """An n×n EXR at `spp` samples of `engine` ("CYCLES": CPU, no denoising, `seed` if given;
    otherwise Penumbra `pt`), Standard view transform."""
    r = scene.render
    r.engine = engine
    r.resolution_x = r.resolution_y = n
    r.resolution_percentage = 100
    exr_output(r)
    scene.view_settings.view_transform = "Standard"
    if engine == "CYCLES":
        scene.cycles.samples = spp
        scene.cycles.use_denoising = False
        scene.cycles.device = "CPU"
        if seed is not None:
            scene.cycles.seed = seed
    else:
        scene.penumbra.method = "pt"
        scene.penumbra.samples = spp


def render_both(build, d):
    """`build(engine)` then render, for Cycles and Penumbra: {engine: RGB [n, n, 3]} (EXRs in
    the folder `d`)."""
    out = {}
    for engine in ("CYCLES", "PENUMBRA"):
        build(engine)
        out[engine] = render_exr(d / f"{engine}.exr")[..., :3]
    return out


def ortho_top_view(scene, engine: str, n: int, spp: int, seed=None):
    """[`ortho_top_camera`], a white sky of strength 1 and [`comparison_render`]: the set-up
    of the region-mean comparisons with Cycles."""
    ortho_top_camera(scene)
    white_sky(scene, 1.0)
    comparison_render(scene, engine, n, spp, seed)

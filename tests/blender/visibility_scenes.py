"""The ray-visibility scenes of tests/blender/test_visibility_cycles.py and their Cycles
references (tests/refs/cycles_visibility.py): a small floor, a cube on it, a sphere point
light in view and a dim grey sky; each variant toggles one Blender setting."""

from __future__ import annotations

import math

import bpy
import numpy as np
from scenes import exr_output, white_sky

SIZE = 48
#: region grid for the comparisons: GRID x GRID blocks of SIZE/GRID pixels
GRID = 4


def _diffuse(name, color):
    """A Principled BSDF with roughness 1 and no specular layer: Lambertian in Cycles and in
    the engine, and the same through the USD route (Blender's MaterialX for a Diffuse BSDF
    node is not read)."""
    mat = bpy.data.materials.new(name)
    if bpy.app.version < (5, 0, 0):
        mat.use_nodes = True
    b = mat.node_tree.nodes["Principled BSDF"]
    b.inputs["Base Color"].default_value = (*color, 1.0)
    b.inputs["Roughness"].default_value = 1.0
    b.inputs["Specular IOR Level"].default_value = 0.0
    return mat


def _light(scene, kind, location, energy, radius, name="lamp"):
    ld = bpy.data.lights.new(name, kind)
    ld.energy = energy
    ld.shadow_soft_size = radius
    lo = bpy.data.objects.new(name, ld)
    lo.location = location
    scene.collection.objects.link(lo)
    return lo


def _base(engine, spp):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    bpy.ops.mesh.primitive_plane_add(size=4, location=(0, 0, 0))
    floor = bpy.context.active_object
    floor.name = "floor"
    floor.data.materials.append(_diffuse("floor", (0.8, 0.8, 0.8)))
    bpy.ops.mesh.primitive_cube_add(size=1, location=(-0.3, 0.2, 0.5))
    cube = bpy.context.active_object
    cube.name = "cube"
    cube.data.materials.append(_diffuse("cube", (0.8, 0.5, 0.3)))
    # seen against the sky: Cycles' lights do not occlude (the camera sees the sky behind
    # the lamp too), the engine's analytic lights do; the dim sky keeps that below 1 %
    lamp = _light(scene, "POINT", (0.9, 0.9, 2.2), 120.0, 0.15)
    lamp.visible_camera = True
    cd = bpy.data.cameras.new("cam")
    cd.lens = 30
    co = bpy.data.objects.new("cam", cd)
    co.location = (0.0, -5.0, 3.6)
    co.rotation_euler = (math.radians(55), 0.0, 0.0)
    scene.collection.objects.link(co)
    scene.camera = co
    white_sky(scene, 0.2)
    r = scene.render
    r.engine = engine
    r.resolution_x = r.resolution_y = SIZE
    r.resolution_percentage = 100
    r.filter_size = 1.5
    exr_output(r)
    if engine == "PENUMBRA":
        scene.penumbra.method = "pt"
        scene.penumbra.samples = spp
        scene.penumbra.seed = 3
    else:
        c = scene.cycles
        c.device = "CPU"
        c.samples = spp
        c.use_adaptive_sampling = False
        c.use_denoising = False
        c.max_bounces = c.diffuse_bounces = c.glossy_bounces = c.transmission_bounces = 32
        c.transparent_max_bounces = 32
        c.volume_bounces = 0
        c.sample_clamp_direct = c.sample_clamp_indirect = 0.0
        c.blur_glossy = 0.0
        c.pixel_filter_type = "BLACKMAN_HARRIS"
        c.filter_width = r.filter_size
        c.seed = 1
        c.use_light_tree = True
    return scene


def _light_camera_off(scene):
    bpy.data.objects["lamp"].visible_camera = False


def _light_diffuse_off(scene):
    bpy.data.objects["lamp"].visible_diffuse = False


def _light_no_shadow(scene):
    bpy.data.objects["lamp"].data.use_shadow = False


def _light_max_bounces_0(scene):
    bpy.data.objects["lamp"].data.cycles.max_bounces = 0


def _cube_camera_off(scene):
    bpy.data.objects["cube"].visible_camera = False


def _cube_shadow_off(scene):
    bpy.data.objects["cube"].visible_shadow = False


def _cube_diffuse_off(scene):
    bpy.data.objects["cube"].visible_diffuse = False


def _cube_holdout(scene):
    bpy.data.objects["cube"].is_holdout = True


def _world_camera_off(scene):
    scene.world.cycles_visibility.camera = False


def _transparent(scene):
    scene.render.film_transparent = True


def _lamp_close(scene, soft):
    lamp = bpy.data.objects["lamp"]
    lamp.visible_camera = False  # seen against the floor (see _base)
    lamp.location = (0.9, -0.6, 0.35)
    lamp.data.shadow_soft_size = 0.3
    lamp.data.use_soft_falloff = soft


def _soft_on(scene):
    _lamp_close(scene, True)


def _soft_off(scene):
    _lamp_close(scene, False)


def _spot(scene, soft):
    lamp = bpy.data.objects["lamp"]
    lamp.visible_camera = False
    lamp.data.type = "SPOT"
    lamp.location = (0.6, -0.3, 0.6)
    lamp.rotation_euler = (math.radians(20), math.radians(10), 0)
    lamp.data.spot_size = math.radians(150)  # the cone's edge off the floor: Cycles softens it by the radius
    lamp.data.shadow_soft_size = 0.2
    lamp.data.use_soft_falloff = soft
    # Cycles' spot of radius 0.2 casts soft shadows, the engine's spot is a point: no shadows here
    bpy.data.objects["cube"].visible_shadow = False


def _spot_soft_on(scene):
    _spot(scene, True)


def _spot_soft_off(scene):
    _spot(scene, False)


def _floor_catcher(scene):
    bpy.data.objects["floor"].is_shadow_catcher = True


def _floor_catcher_transparent(scene):
    _floor_catcher(scene)
    scene.render.film_transparent = True


VARIANTS = {
    "base": lambda s: None,
    "light_camera_off": _light_camera_off,
    "light_diffuse_off": _light_diffuse_off,
    "light_no_shadow": _light_no_shadow,
    "light_max_bounces_0": _light_max_bounces_0,
    "cube_camera_off": _cube_camera_off,
    "cube_shadow_off": _cube_shadow_off,
    "cube_diffuse_off": _cube_diffuse_off,
    "cube_holdout": _cube_holdout,
    "transparent": _transparent,
    "world_camera_off": _world_camera_off,
    "soft_falloff_on": _soft_on,
    "soft_falloff_off": _soft_off,
    "spot_soft_on": _spot_soft_on,
    "spot_soft_off": _spot_soft_off,
    "floor_catcher": _floor_catcher,
    "floor_catcher_transparent": _floor_catcher_transparent,
}


def build(variant: str, engine="PENUMBRA", spp=256):
    scene = _base(engine, spp)
    VARIANTS[variant](scene)
    return scene


def region_means(img: np.ndarray) -> np.ndarray:
    """Mean RGBA per block: [GRID, GRID, 4] (rows from the top)."""
    b = SIZE // GRID
    return img[: b * GRID, : b * GRID].reshape(GRID, b, GRID, b, 4).mean(axis=(1, 3))

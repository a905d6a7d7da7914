"""Cycles (Blender as the `bpy` module) on a scene Penumbra loads, for `make bench`.

Run with the bpy venv (penumbra's python/ on PYTHONPATH):

    .venv-bpy/bin/python benches/cycles_anchor.py SCENE.usda WxH SPP [EQUAL_TIME_S] OUT_DIR

The scene is rebuilt in Blender from exactly the arrays Penumbra renders
(`penumbra.usd.read_usd`): meshes with their world matrices, diffuse colours,
one-sided emission (Emission strength × (1 − Backfacing), since Penumbra's
emission is one-sided unless `emission_two_sided`), the pinhole camera.
Cycles settings: CPU, no adaptive sampling, no denoising, no clamping, filter
glossy 0, box filter 1 px, 1024 bounces of every kind (unbounded, as the
Penumbra `pt` default), caustics on, 32-bit EXR. Prints one JSON line:
{"version", "time_at_spp_s", "equal_time_spp", "equal_time_s", "exr_at_spp", "exr_equal_time"}.
Times are the wall time of `bpy.ops.render.render` (scene sync and BVH build included, as
Penumbra's wall time includes its build).
"""

import json
import math
import os
import sys
import time

import bpy
import numpy as np
from mathutils import Matrix

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from blender_addon.deps import ensure_pxr  # noqa: E402  (Blender's own pxr)

ensure_pxr()
from penumbra.usd import read_usd  # noqa: E402


def unsupported(what):
    raise SystemExit(f"benches/cycles_anchor.py: {what} is not expressed for Cycles here")


def material(name, d):
    mat = bpy.data.materials.new(name)
    if bpy.app.version < (5, 0, 0):
        mat.use_nodes = True
    nt = mat.node_tree
    for n in list(nt.nodes):
        if n.bl_idname != "ShaderNodeOutputMaterial":
            nt.nodes.remove(n)
    out = nt.nodes["Material Output"]
    if d.get("type", "diffuse") != "diffuse":
        unsupported(f"material type {d.get('type')!r}")
    diff = nt.nodes.new("ShaderNodeBsdfDiffuse")
    diff.inputs["Color"].default_value = (*d.get("base_color", [0.8] * 3), 1.0)
    shader = diff.outputs["BSDF"]
    if any(x > 0 for x in d.get("emission", [0, 0, 0])):
        em = nt.nodes.new("ShaderNodeEmission")
        em.inputs["Color"].default_value = (*d["emission"], 1.0)
        if d.get("emission_two_sided"):
            em.inputs["Strength"].default_value = 1.0
        else:
            geo = nt.nodes.new("ShaderNodeNewGeometry")
            front = nt.nodes.new("ShaderNodeMath")
            front.operation = "SUBTRACT"
            front.inputs[0].default_value = 1.0
            nt.links.new(geo.outputs["Backfacing"], front.inputs[1])
            nt.links.new(front.outputs["Value"], em.inputs["Strength"])
        add = nt.nodes.new("ShaderNodeAddShader")
        nt.links.new(shader, add.inputs[0])
        nt.links.new(em.outputs["Emission"], add.inputs[1])
        shader = add.outputs["Shader"]
    nt.links.new(shader, out.inputs["Surface"])
    return mat


def build(path, w, h):
    sd = read_usd(path)
    if sd.lights or sd.environment is not None:
        unsupported("an analytic light or an environment")
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    mats = [material(n, d) for n, d in sd.materials]
    for inst in sd.instances:
        m = sd.meshes[inst.mesh]
        me = bpy.data.meshes.new(m.name)
        me.from_pydata(m.positions.tolist(), [], m.indices.tolist())
        for mt in mats:
            me.materials.append(mt)
        ids = m.material_ids if m.material_ids is not None else np.zeros(len(m.indices), np.uint32)
        me.polygons.foreach_set("material_index", ids.astype(np.int32))
        me.update()
        ob = bpy.data.objects.new(inst.name, me)
        ob.matrix_world = Matrix([list(r) for r in np.asarray(inst.transform)])  # rows
        scene.collection.objects.link(ob)
    c = sd.camera
    if c is None or c["type"] != "pinhole" or any(c.get("shift", [0, 0])):
        unsupported("a camera other than an unshifted pinhole")
    cd = bpy.data.cameras.new("cam")
    cd.sensor_fit = "HORIZONTAL" if c.get("fov_axis", "x") == "x" else "VERTICAL"
    cd.angle = math.radians(c["fov"])
    cd.clip_start = 1e-3
    co = bpy.data.objects.new("cam", cd)
    co.matrix_world = Matrix([list(r) for r in np.asarray(c["transform"])])
    scene.collection.objects.link(co)
    scene.camera = co
    w0 = bpy.data.worlds.new("black")
    if bpy.app.version < (5, 0, 0):
        w0.use_nodes = True
    w0.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
    scene.world = w0
    r = scene.render
    r.engine = "CYCLES"
    r.resolution_x, r.resolution_y, r.resolution_percentage = w, h, 100
    r.image_settings.file_format = "OPEN_EXR"
    r.image_settings.color_depth = "32"
    r.image_settings.color_mode = "RGB"
    cy = scene.cycles
    cy.device = "CPU"
    cy.use_adaptive_sampling = False
    cy.use_denoising = False
    cy.max_bounces = cy.diffuse_bounces = cy.glossy_bounces = cy.transmission_bounces = 1024
    cy.transparent_max_bounces = 1024
    cy.sample_clamp_direct = cy.sample_clamp_indirect = 0.0
    cy.blur_glossy = 0.0
    cy.caustics_reflective = cy.caustics_refractive = True
    cy.pixel_filter_type = "BOX"
    cy.filter_width = 1.0
    scene.view_settings.view_transform = "Standard"
    return scene


def render(scene, spp, seed, path):
    scene.cycles.samples = spp
    scene.cycles.seed = seed
    scene.render.filepath = path
    t0 = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    return time.perf_counter() - t0


def main():
    path, size, spp = sys.argv[1], sys.argv[2], int(sys.argv[3])
    equal_time = float(sys.argv[4]) if len(sys.argv) > 5 else None
    out_dir = sys.argv[-1]
    w, h = (int(x) for x in size.split("x"))
    scene = build(path, w, h)
    os.makedirs(out_dir, exist_ok=True)
    render(scene, 4, 99, os.path.join(out_dir, "cycles-warm.exr"))
    a = os.path.join(out_dir, "cycles-spp.exr")
    t = min(render(scene, spp, s, a) for s in (1, 2))
    res = {"version": bpy.app.version_string, "time_at_spp_s": t, "exr_at_spp": a}
    if equal_time:
        eq_spp = max(int(round(equal_time / (t / spp))), 1)
        b = os.path.join(out_dir, "cycles-equal-time.exr")
        res.update(equal_time_spp=eq_spp, equal_time_s=render(scene, eq_spp, 7, b), exr_equal_time=b)
    print("CYCLES_RESULT " + json.dumps(res))


if __name__ == "__main__":
    main()

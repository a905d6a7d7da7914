"""The ``bpy`` scene transfer: the evaluated depsgraph -> ``penumbra.Scene``.

Meshes: one ``add_mesh`` per distinct evaluated mesh (instances and linked
duplicates share it), one ``add_instance`` per object instance; arrays come
from ``foreach_get`` (no Python loop over vertices or triangles): positions,
corner normals [T,3,3], active UVs [T,3,2], material ids. Lights and world in
Cycles' units (:mod:`penumbra.light_units`). The camera is built by
:func:`camera_dict` (shared with the USD route).
"""

from __future__ import annotations

import math
import time

import bpy
import numpy as np

from .deps import penumbra
from .materials import MaterialConverter, image_pixels
from .visibility import film_dict, light_options, object_visibility
from .mesh_topology import send_edges
from .object_info import object_info
from penumbra.light_units import blender_light

GEOMETRY_TYPES = {"MESH", "CURVE", "SURFACE", "FONT", "META"}


class Cancelled(Exception):
    """Esc during the export (either route: this one or USD)."""


def _m4(m) -> np.ndarray:
    return np.array(m, dtype=np.float64).reshape(4, 4)


def _scaled(m: np.ndarray, unit: float) -> np.ndarray:
    """A world matrix with the scene's unit scale applied (everything scales about the origin)."""
    if unit == 1.0:
        return m
    s = np.diag([unit, unit, unit, 1.0])
    return s @ m


def _rigid(m: np.ndarray):
    """(orthonormal local->world matrix, per-axis scale) of an affine matrix."""
    r = m.copy()
    scale = np.linalg.norm(m[:3, :3], axis=0)
    scale[scale == 0] = 1.0
    r[:3, :3] = m[:3, :3] / scale
    return r, scale


# --- camera ------------------------------------------------------------------------------------
def camera_dict(scene, cam_obj, width: int, height: int, unit: float, warn) -> dict:
    """Blender camera -> engine camera dict (pinhole / thin_lens / orthographic)."""
    cam = cam_obj.data
    m, _ = _rigid(_scaled(_m4(cam_obj.matrix_world), unit))
    r = scene.render
    aspect_w = width * r.pixel_aspect_x
    aspect_h = height * r.pixel_aspect_y
    fit = cam.sensor_fit
    if fit == "AUTO":
        axis = "x" if aspect_w >= aspect_h else "y"
        sensor = cam.sensor_width
    elif fit == "HORIZONTAL":
        axis, sensor = "x", cam.sensor_width
    else:
        axis, sensor = "y", cam.sensor_height
    d = {"transform": m.tolist(), "fov_axis": axis}
    if cam.shift_x or cam.shift_y:
        d["shift"] = [float(cam.shift_x), float(cam.shift_y)]
    if cam.type == "ORTHO":
        d["type"] = "orthographic"
        d["ortho_size"] = float(cam.ortho_scale) * unit
        return d
    if cam.type != "PERSP":
        warn(f"camera '{cam_obj.name}': type {cam.type} not supported (perspective used)")
    d["fov"] = math.degrees(2.0 * math.atan(sensor / (2.0 * cam.lens)))
    dof = cam.dof
    if dof.use_dof and dof.aperture_fstop > 0:
        if dof.focus_object is not None:
            fo = _scaled(_m4(dof.focus_object.matrix_world), unit)[:3, 3]
            dist = float(np.dot(fo - m[:3, 3], -m[:3, 2]))
        else:
            dist = float(dof.focus_distance) * unit
        d["type"] = "thin_lens"
        d["focal_length"] = cam.lens / 1000.0 * unit
        d["fstop"] = float(dof.aperture_fstop)
        d["focus_distance"] = max(dist, 1e-4)
    else:
        d["type"] = "pinhole"
    return d


# --- lights ------------------------------------------------------------------------------------
def light_dict(obj, mw: np.ndarray, unit: float, warn):
    """Blender light (object, world matrix) -> (engine light dict) or None; units in
    :func:`penumbra.light_units.blender_light`."""
    m, scale = _rigid(_scaled(mw, unit))
    return blender_light(obj.data, m, scale, unit, warn, obj.name)


# --- world -------------------------------------------------------------------------------------
def environment_dict(world, scene, warn):
    if world is None:
        return None
    tree = world.node_tree if (bpy.app.version >= (5, 0, 0) or world.use_nodes) else None
    if tree is None:
        return {"color": [float(x) for x in world.color]}
    out = next((n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputWorld" and n.is_active_output), None)
    out = out or next((n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputWorld"), None)
    if out is None or not out.inputs["Surface"].is_linked:
        return None
    bg = out.inputs["Surface"].links[0].from_node
    if bg.bl_idname != "ShaderNodeBackground":
        warn(f"world '{world.name}': {bg.bl_idname} not supported (black world)")
        return None
    strength = float(bg.inputs["Strength"].default_value)
    col = bg.inputs["Color"]
    if col.is_linked:
        src = col.links[0].from_node
        if src.bl_idname == "ShaderNodeTexEnvironment" and src.image is not None:
            if src.projection != "EQUIRECTANGULAR":
                warn(f"world '{world.name}': {src.projection} projection not supported (equirectangular used)")
            try:
                tid = scene.add_texture(src.image.name, image_pixels(src.image), wrap="repeat")
                return {"texture": tid, "color": [strength] * 3}
            except Exception as e:
                warn(f"world '{world.name}': image '{src.image.name}' not used ({e})")
        else:
            warn(f"world '{world.name}': Background colour linked to {src.bl_idname} (its default value is used)")
    c = [float(x) * strength for x in list(col.default_value)[:3]]
    return {"color": c}


# --- meshes ------------------------------------------------------------------------------------
def _corner_colors(me, loops, verts, nt):
    """The render colour attribute per triangle corner [T,3,3] (linear RGB), or None."""
    attrs = getattr(me, "color_attributes", None)
    if not attrs:
        return None
    ca = attrs[attrs.render_color_index] if 0 <= attrs.render_color_index < len(attrs) else attrs.active_color
    if ca is None or ca.domain not in ("POINT", "CORNER"):
        return None
    buf = np.empty(len(ca.data) * 4, dtype=np.float32)
    ca.data.foreach_get("color", buf)
    rgba = buf.reshape(-1, 4)
    pick = loops if ca.domain == "CORNER" else verts
    return np.ascontiguousarray(rgba[pick, :3].reshape(nt, 3, 3))


def mesh_arrays(obj):
    """(positions [V,3], indices [T,3], normals [T,3,3], uvs [T,3,2] or None, material index [T],
    colours [T,3,3] or None (the render colour attribute, linear)) of an evaluated object, or None
    when it has no triangles."""
    me = obj.to_mesh()
    try:
        if me is None:
            return None
        me.calc_loop_triangles()
        nt = len(me.loop_triangles)
        if nt == 0:
            return None
        nv = len(me.vertices)
        pos = np.empty(nv * 3, dtype=np.float32)
        me.vertices.foreach_get("co", pos)
        idx = np.empty(nt * 3, dtype=np.int32)
        me.loop_triangles.foreach_get("vertices", idx)
        loops = np.empty(nt * 3, dtype=np.int32)
        me.loop_triangles.foreach_get("loops", loops)
        nl = len(me.loops)
        cn = np.empty(nl * 3, dtype=np.float32)
        if hasattr(me, "corner_normals"):
            me.corner_normals.foreach_get("vector", cn)
        else:  # Blender < 4.1
            me.calc_normals_split()
            me.loops.foreach_get("normal", cn)
        normals = cn.reshape(nl, 3)[loops].reshape(nt, 3, 3)
        uvs = None
        uvl = me.uv_layers.active
        if uvl is not None:
            uv = np.empty(nl * 2, dtype=np.float32)
            uvl.data.foreach_get("uv", uv)
            uvs = uv.reshape(nl, 2)[loops].reshape(nt, 3, 2)
        mi = np.empty(nt, dtype=np.int32)
        me.loop_triangles.foreach_get("material_index", mi)
        return (pos.reshape(nv, 3), idx.reshape(nt, 3).astype(np.uint32), normals, uvs, mi,
                _corner_colors(me, loops, idx, nt))
    finally:
        obj.to_mesh_clear()


def build_scene(depsgraph, width: int, height: int, warn, stats: dict, index: dict | None = None,
                camera: bool = True, cancelled=lambda: False):
    """The evaluated scene as a ``penumbra.Scene`` (camera included unless ``camera`` is false).
    ``cancelled()`` (Esc) is asked before each object instance: True raises ``Cancelled``.
    ``index`` (a viewport's): filled with where each Blender datablock went — ``instances``
    {object name: [(instance id, is a duplicate)]}, ``lights`` {object name: light id},
    ``materials`` {material name: material id}, ``converter`` — for incremental updates."""
    t0 = time.perf_counter()
    bscene = depsgraph.scene_eval if hasattr(depsgraph, "scene_eval") else depsgraph.scene
    unit = float(bscene.unit_settings.scale_length) or 1.0
    scene = penumbra.Scene()
    conv = MaterialConverter(scene, warn)
    mat_ids: dict = {}

    def material_id(mat):
        key = mat.name if mat is not None else None
        if key not in mat_ids:
            mat_ids[key] = scene.add_material(key or "default", conv.convert(mat))
        return mat_ids[key]

    book = index if index is not None else {}
    book.update(instances={}, lights={}, materials=mat_ids, converter=conv)
    meshes: dict = {}  # key -> mesh id (or None: no triangles)
    n_inst = n_tri = n_lights = 0
    for inst in depsgraph.object_instances:
        if cancelled():
            raise Cancelled("cancelled during the export")
        obj = inst.object
        if obj.type == "LIGHT":
            d = light_dict(obj, _m4(inst.matrix_world), unit, warn)
            if d is not None:
                d.update(light_options(obj))
                book["lights"][obj.name] = scene.add_light(obj.name, d)
                n_lights += 1
            continue
        if obj.type not in GEOMETRY_TYPES or not inst.show_self:
            continue
        slots = tuple(s.material.name if s.material else "" for s in obj.material_slots)
        key = (obj.data.as_pointer() if obj.data is not None else obj.as_pointer(), slots)
        if key not in meshes:
            arrays = mesh_arrays(obj)
            if arrays is None:
                meshes[key] = None
            else:
                pos, idx, nrm, uvs, mi, cols = arrays
                if not np.isfinite(pos).all():
                    warn(f"object '{obj.name}': non-finite vertex positions (skipped)")
                    meshes[key] = None
                    continue
                if obj.material_slots:
                    table = np.array([material_id(s.material) for s in obj.material_slots], dtype=np.uint32)
                    mids = table[np.clip(mi, 0, len(table) - 1)]
                else:
                    mids = np.full(len(idx), material_id(None), dtype=np.uint32)
                meshes[key] = scene.add_mesh(obj.data.name if obj.data else obj.name, pos, idx,
                                             normals=nrm, uvs=uvs, material_ids=mids, colors=cols)
                send_edges(scene, meshes[key], obj)
                n_tri += len(idx)
        mid = meshes[key]
        if mid is None:
            continue
        iid = scene.add_instance(mid, _scaled(_m4(inst.matrix_world), unit), obj.name,
                                 visibility=object_visibility(obj))
        scene.set_instance_info(iid, object_info(obj, inst))
        book["instances"].setdefault(obj.name, []).append((iid, bool(inst.is_instance)))
        n_inst += 1

    env = environment_dict(bscene.world, scene, warn)
    vis = getattr(bscene.world, "cycles_visibility", None) if bscene.world is not None else None
    if env is not None and vis is not None and not vis.camera:
        env["camera_visible"] = False  # World ▸ Ray Visibility ▸ Camera
    if env is not None:
        scene.set_environment(env)
    cam = bscene.camera
    if camera:
        if cam is None:
            raise RuntimeError("the scene has no camera")
        scene.set_camera(camera_dict(bscene, cam, width, height, unit, warn))
    scene.set_film(film_dict(bscene))
    stats.update({"meshes": sum(1 for v in meshes.values() if v is not None), "instances": n_inst,
                  "triangles": n_tri, "lights": n_lights, "export_seconds": time.perf_counter() - t0})
    return scene

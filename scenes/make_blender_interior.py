"""Write ``blender-interior.usda``: an interior modelled in Blender and exported by Blender's own
USD exporter (Blender 5.0.1 as the ``bpy`` module, MaterialX network on), the ``pt`` anchor
scene of ``make bench`` that neither Penumbra's generator nor a hand-written stage made.

    .venv-bpy/bin/python scenes/make_blender_interior.py     (make blender-interior)

Two rooms (4 × 4 m and 3 × 4 m, 2.6 m high) joined by a 1 × 2.1 m doorway. The first is lit by
a 0.8 × 0.8 m Emission panel (strength 30, warm white) 5 cm under its ceiling; the second, where
the camera stands looking back through the doorway, only by a reading lamp: a 6 cm glowing disc
(strength 200) inside a shade open at both ends, so most of what the camera sees is indirect. Furniture in both: a table (beveled top, four cylinder legs), a
sofa of beveled boxes, shelves with books, a subdivided sphere on a plinth. Every material is a
Diffuse BSDF (Lambertian albedos 0.05–0.8) or the Emission shader, so Mitsuba 3 and Cycles
express the scene exactly; Blender writes them as MaterialX ``ND_surface`` closures
(:mod:`penumbra.materials_usd_surface`). No analytic lights, no world light.
"""

import math
import os
import sys

import bpy

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "blender-interior.usda")

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
_mats = {}


def material(name, color=None, emission=None):
    if name in _mats:
        return _mats[name]
    m = bpy.data.materials.new(name)
    if bpy.app.version < (5, 0, 0):
        m.use_nodes = True
    nt = m.node_tree
    for n in list(nt.nodes):
        if n.bl_idname != "ShaderNodeOutputMaterial":
            nt.nodes.remove(n)
    if emission is not None:
        node = nt.nodes.new("ShaderNodeEmission")
        node.inputs["Color"].default_value = (*emission[0], 1.0)
        node.inputs["Strength"].default_value = emission[1]
    else:
        node = nt.nodes.new("ShaderNodeBsdfDiffuse")
        node.inputs["Color"].default_value = (*color, 1.0)
    nt.links.new(node.outputs[0], nt.nodes["Material Output"].inputs["Surface"])
    _mats[name] = m
    return m


def box(name, center, size, mat, bevel=0.0):
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=center)
    o = bpy.context.object
    o.name = name
    o.scale = size
    bpy.ops.object.transform_apply(scale=True)
    if bevel > 0:
        mod = o.modifiers.new("bevel", "BEVEL")
        mod.width, mod.segments = bevel, 4
    o.data.materials.append(mat)
    return o


def cylinder(name, center, radius, depth, mat, caps=True):
    bpy.ops.mesh.primitive_cylinder_add(vertices=24, radius=radius, depth=depth, location=center,
                                        end_fill_type="NGON" if caps else "NOTHING")
    o = bpy.context.object
    o.name = name
    o.data.materials.append(mat)
    return o


def wall_with_door(name, x, y0, y1, h, door, mat):
    """A wall in the plane x = const from y0 to y1, with a door opening (ya, yb, height)."""
    ya, yb, dh = door
    t = 0.1
    box(name + "_a", (x, (y0 + ya) / 2, h / 2), (t, ya - y0, h), mat)
    box(name + "_b", (x, (yb + y1) / 2, h / 2), (t, y1 - yb, h), mat)
    box(name + "_top", (x, (ya + yb) / 2, (dh + h) / 2), (t, yb - ya, h - dh), mat)


H = 2.6
wall = material("wall", (0.72, 0.7, 0.66))
wall_b = material("wall_blue", (0.35, 0.45, 0.6))
floor = material("floor", (0.45, 0.3, 0.2))
ceiling = material("ceiling", (0.8, 0.8, 0.8))
wood = material("wood", (0.5, 0.33, 0.18))
fabric = material("fabric", (0.6, 0.12, 0.1))
white = material("white", (0.8, 0.78, 0.75))
dark = material("dark", (0.05, 0.05, 0.06))
books = [material(f"book{i}", c) for i, c in enumerate(
    [(0.7, 0.6, 0.1), (0.1, 0.3, 0.6), (0.15, 0.5, 0.2), (0.6, 0.6, 0.6), (0.5, 0.1, 0.3)])]
lamp = material("lamp", emission=((1.0, 0.9, 0.75), 30.0))

# shell: room A x in [0, 4], room B x in [4, 7], y in [0, 4]
box("floor", (3.5, 2.0, -0.05), (7.2, 4.2, 0.1), floor)
box("ceiling", (3.5, 2.0, H + 0.05), (7.2, 4.2, 0.1), ceiling)
box("wall_south", (3.5, -0.05, H / 2), (7.2, 0.1, H), wall)
box("wall_north", (3.5, 4.05, H / 2), (7.2, 0.1, H), wall)
box("wall_west", (-0.05, 2.0, H / 2), (0.1, 4.2, H), wall)
box("wall_east", (7.05, 2.0, H / 2), (0.1, 4.2, H), wall_b)
wall_with_door("wall_mid", 4.0, 0.0, 4.0, H, (1.4, 2.4, 2.1), wall)

# room A: the lamp, a table, a sofa
box("lamp_panel", (2.0, 2.0, H - 0.05), (0.8, 0.8, 0.02), lamp)
box("table_top", (1.6, 1.4, 0.75), (1.4, 0.8, 0.05), wood, bevel=0.01)
for i, (dx, dy) in enumerate([(-0.6, -0.32), (0.6, -0.32), (-0.6, 0.32), (0.6, 0.32)]):
    cylinder(f"table_leg{i}", (1.6 + dx, 1.4 + dy, 0.365), 0.03, 0.73, wood)
box("sofa_base", (1.2, 3.5, 0.22), (2.0, 0.8, 0.44), fabric, bevel=0.05)
box("sofa_back", (1.2, 3.85, 0.6), (2.0, 0.2, 0.8), fabric, bevel=0.05)
for i, x in enumerate((0.25, 2.15)):
    box(f"sofa_arm{i}", (x, 3.5, 0.5), (0.2, 0.8, 0.4), fabric, bevel=0.04)

# room B: shelves with books, a sphere on a plinth, a low cabinet
for k in range(4):
    box(f"shelf{k}", (6.8, 2.0, 0.3 + 0.5 * k), (0.35, 1.6, 0.03), white)
    for j in range(9):
        hgt = 0.22 + 0.04 * ((j * 7 + k * 3) % 5)
        box(f"book{k}_{j}", (6.8, 1.35 + 0.15 * j, 0.3 + 0.5 * k + 0.015 + hgt / 2), (0.25, 0.1, hgt),
            books[(j + k) % len(books)])
box("shelf_side0", (6.8, 1.18, 1.0), (0.35, 0.03, 2.0), white)
box("shelf_side1", (6.8, 2.82, 1.0), (0.35, 0.03, 2.0), white)
box("plinth", (5.4, 0.8, 0.45), (0.4, 0.4, 0.9), white, bevel=0.01)
bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24, radius=0.2, location=(5.4, 0.8, 1.1))
sph = bpy.context.object
sph.name = "sculpture"
sph.data.materials.append(white)
box("cabinet", (5.2, 3.7, 0.3), (1.2, 0.5, 0.6), dark, bevel=0.02)
# a reading lamp on the cabinet: a shade (open at both ends) around a small glowing disc
cylinder("lamp_shade", (5.2, 3.7, 0.95), 0.15, 0.25, white, caps=False)
bpy.ops.mesh.primitive_circle_add(vertices=24, radius=0.06, fill_type="NGON", location=(5.2, 3.7, 0.9))
bulb = bpy.context.object
bulb.name = "lamp_bulb"
bulb.data.materials.append(material("bulb", emission=((1.0, 0.85, 0.6), 200.0)))

# camera in room B, looking back west through the doorway
bpy.ops.object.camera_add(location=(6.7, 0.5, 1.5))
cam = bpy.context.object
cam.name = "Camera"
cam.data.lens = 20.0
cam.rotation_euler = (math.radians(85.0), 0.0, math.radians(62.0))
scene.camera = cam
scene.render.resolution_x, scene.render.resolution_y = 320, 240
props = {p.identifier for p in bpy.ops.wm.usd_export.get_rna_type().properties}
kw = dict(filepath=OUT, export_subdivision="TESSELLATE", generate_materialx_network=True,
          evaluation_mode="RENDER", export_animation=False, export_lights=False)
bpy.ops.wm.usd_export(**{k: v for k, v in kw.items() if k in props})
print("wrote", OUT)

"""Re-create ``blender-5.0.1-closures.usda`` with Blender as a Python module (see README.md here).

Not run by the tests::

    .venv-bpy/bin/python tests/python/data/make_blender_closures_fixture.py

Shader nodes other than the Principled BSDF, as Blender 5.0.1 exports them with
``generate_materialx_network=True``: a Diffuse BSDF (colour 0.7, 0.6, 0.5), a Diffuse BSDF of
roughness 0.5, a Diffuse BSDF whose Color is ``textures/checker.png``, an Emission shader (colour
(1, 0.5, 0.25), strength 4) and a Glossy BSDF; one plane each, and a camera.
"""

import os
import sys

import bpy

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, f"blender-{bpy.app.version_string}-closures.usda")

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene


def material(name, kind, **inputs):
    m = bpy.data.materials.new(name)
    if bpy.app.version < (5, 0, 0):
        m.use_nodes = True
    nt = m.node_tree
    for n in list(nt.nodes):
        if n.bl_idname != "ShaderNodeOutputMaterial":
            nt.nodes.remove(n)
    node = nt.nodes.new(kind)
    for k, v in inputs.items():
        if k == "image":
            tex = nt.nodes.new("ShaderNodeTexImage")
            tex.image = bpy.data.images.load(os.path.join(HERE, "textures", v))
            nt.links.new(tex.outputs["Color"], node.inputs["Color"])
        else:
            node.inputs[k].default_value = v
    nt.links.new(node.outputs[0], nt.nodes["Material Output"].inputs["Surface"])
    return m


mats = [
    material("Diffuse", "ShaderNodeBsdfDiffuse", Color=(0.7, 0.6, 0.5, 1.0)),
    material("RoughDiffuse", "ShaderNodeBsdfDiffuse", Color=(0.2, 0.4, 0.6, 1.0), Roughness=0.5),
    material("TexturedDiffuse", "ShaderNodeBsdfDiffuse", image="checker.png"),
    material("Lamp", "ShaderNodeEmission", Color=(1.0, 0.5, 0.25, 1.0), Strength=4.0),
    material("Glossy", "ShaderNodeBsdfAnisotropic", Color=(0.9, 0.9, 0.9, 1.0), Roughness=0.3),
]
for i, m in enumerate(mats):
    bpy.ops.mesh.primitive_plane_add(size=1.0, location=(1.2 * i, 0, 0))
    o = bpy.context.object
    o.name = m.name + "Plane"
    o.data.materials.append(m)
bpy.ops.object.camera_add(location=(2.4, -5, 3), rotation=(1.0, 0, 0))
scene.camera = bpy.context.object
bpy.ops.wm.usd_export(filepath=OUT, export_subdivision="TESSELLATE", generate_materialx_network=True,
                      evaluation_mode="RENDER", export_animation=False, relative_paths=True)
print("wrote", OUT)

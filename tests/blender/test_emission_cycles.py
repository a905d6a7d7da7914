"""Emission driven by nodes renders like Cycles: seen from above by an orthographic camera
under a dim sky, a grey Diffuse floor lit only by three emissive planes hanging over it — an Emission
shader whose Color is an Image Texture (4 × 4 float texels, Linear, Extend) at Strength 3, a
Principled BSDF whose Emission Color is a checker (Strength 2), and a Mix Shader of a Diffuse
and an Emission (4) whose factor is a gradient (per hit). Penumbra (the add-on's export,
path tracing) against Cycles 5.0.1 at the same settings: the mean of each lamp's top (what
the camera sees) and of the floor around each lamp (what it lights) within 1 % per channel
(2 % for the dim floor under the mix); the lamp's texels correlate pixel by pixel."""

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import scenes  # noqa: E402

N = 48
SPP = 512
HEIGHT = 0.35
LAMPS = {"image": (-0.5, 0.45), "checker": (0.5, 0.45), "mix": (0.0, -0.5)}
LAMP_SIZE = 0.5
TEXELS = np.array([[(0.9, 0.2, 0.1), (0.1, 0.8, 0.3), (0.2, 0.3, 1.0), (1.0, 1.0, 1.0)],
                   [(0.0, 0.0, 0.0), (0.6, 0.6, 0.1), (0.3, 0.0, 0.7), (0.1, 0.5, 0.9)],
                   [(1.0, 0.5, 0.0), (0.2, 0.2, 0.2), (0.0, 0.9, 0.9), (0.7, 0.1, 0.4)],
                   [(0.4, 0.8, 0.2), (0.9, 0.9, 0.5), (0.05, 0.1, 0.3), (0.8, 0.3, 0.6)]], np.float32)


def _image():
    img = bpy.data.images.new("texels", 4, 4, alpha=True, float_buffer=True)
    img.colorspace_settings.name = "Linear Rec.709"  # before the pixels: it regenerates them
    rgba = np.concatenate([TEXELS, np.ones((4, 4, 1), np.float32)], axis=2)
    img.pixels.foreach_set(rgba[::-1].ravel())  # Blender's rows start at the bottom
    img.update()
    img.pack()
    return img


def _lamp(name, tree, out):
    n = tree.nodes
    if name == "image":
        tex = n.new("ShaderNodeTexImage")
        tex.image = _image()
        tex.interpolation = "Linear"
        tex.extension = "EXTEND"
        e = n.new("ShaderNodeEmission")
        e.inputs["Strength"].default_value = 3.0
        tree.links.new(tex.outputs["Color"], e.inputs["Color"])
        tree.links.new(e.outputs[0], out.inputs["Surface"])
    elif name == "checker":
        ck = n.new("ShaderNodeTexChecker")
        ck.inputs["Scale"].default_value = 3.0
        ck.inputs["Color1"].default_value = (1.0, 0.8, 0.3, 1)
        ck.inputs["Color2"].default_value = (0.1, 0.2, 0.9, 1)
        tc = n.new("ShaderNodeTexCoord")
        tree.links.new(tc.outputs["UV"], ck.inputs["Vector"])
        p = n.new("ShaderNodeBsdfPrincipled")
        p.inputs["Base Color"].default_value = (0.0, 0.0, 0.0, 1)
        p.inputs["Roughness"].default_value = 1.0
        p.inputs["Emission Strength"].default_value = 2.0
        tree.links.new(ck.outputs["Color"], p.inputs["Emission Color"])
        tree.links.new(p.outputs[0], out.inputs["Surface"])
    else:
        tc = n.new("ShaderNodeTexCoord")
        g = n.new("ShaderNodeTexGradient")
        tree.links.new(tc.outputs["UV"], g.inputs["Vector"])
        d = n.new("ShaderNodeBsdfDiffuse")
        d.inputs["Color"].default_value = (0.0, 0.0, 0.0, 1)
        e = n.new("ShaderNodeEmission")
        e.inputs["Color"].default_value = (1.0, 0.9, 0.7, 1)
        e.inputs["Strength"].default_value = 4.0
        m = n.new("ShaderNodeMixShader")
        tree.links.new(g.outputs["Fac"], m.inputs[0])
        tree.links.new(d.outputs[0], m.inputs[1])
        tree.links.new(e.outputs[0], m.inputs[2])
        tree.links.new(m.outputs[0], out.inputs["Surface"])


def _scene(engine):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    bpy.ops.mesh.primitive_plane_add(size=2.2, location=(0, 0, 0))
    floor = bpy.context.active_object
    fm = bpy.data.materials.new("floor")
    if bpy.app.version < (5, 0, 0):
        fm.use_nodes = True
    ft = fm.node_tree
    ft.nodes.clear()
    fd = ft.nodes.new("ShaderNodeBsdfDiffuse")
    fd.inputs["Color"].default_value = (0.8, 0.8, 0.8, 1)
    ft.links.new(fd.outputs[0], ft.nodes.new("ShaderNodeOutputMaterial").inputs["Surface"])
    floor.data.materials.append(fm)
    for name, (x, y) in LAMPS.items():
        bpy.ops.mesh.primitive_plane_add(size=LAMP_SIZE, location=(x, y, HEIGHT))
        obj = bpy.context.active_object
        mat = bpy.data.materials.new(name)
        if bpy.app.version < (5, 0, 0):
            mat.use_nodes = True
        tree = mat.node_tree
        tree.nodes.clear()
        out = tree.nodes.new("ShaderNodeOutputMaterial")
        _lamp(name, tree, out)
        obj.data.materials.append(mat)
    scenes.ortho_top_view(scene, engine, N, SPP, seed=5)
    scene.world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.02


def _grid():
    c = (np.arange(N) + 0.5) / N * 2.2 - 1.1
    return np.meshgrid(c, -c)


def _regions():
    x, y = _grid()
    out = {}
    h = LAMP_SIZE / 2
    for k, (px, py) in LAMPS.items():
        dx, dy = np.abs(x - px), np.abs(y - py)
        out[f"{k} lamp"] = (dx < h - 0.05) & (dy < h - 0.05)
        out[f"{k} floor"] = (np.maximum(dx, dy) > h + 0.03) & (np.maximum(dx, dy) < h + 0.2)
    return out


@pytest.fixture(scope="module")
def renders(addon, tmp_path_factory):
    d = tmp_path_factory.mktemp("emission")
    return scenes.render_both(_scene, d)


@pytest.mark.parametrize("region", list(_regions()))
def test_region_mean_within_1_percent_of_cycles(renders, region):
    m = _regions()[region]
    ours = renders["PENUMBRA"][m].mean(axis=0)
    cyc = renders["CYCLES"][m].mean(axis=0)
    print(region, ours, cyc, ours / cyc - 1)
    assert np.isfinite(renders["PENUMBRA"]).all()
    bound = 0.02 if region == "mix floor" else 0.01
    assert np.all(np.abs(ours / cyc - 1) < bound), f"{region}: penumbra {ours} vs Cycles {cyc}"


def test_textured_lamp_matches_pixel_by_pixel(renders):
    m = _regions()["image lamp"]
    a = renders["PENUMBRA"][m]
    b = renders["CYCLES"][m]
    assert a.std() > 0.3
    for c in range(3):
        assert np.corrcoef(a[:, c], b[:, c])[0, 1] > 0.99

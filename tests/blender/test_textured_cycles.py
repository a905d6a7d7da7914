"""A node-textured scene renders like Cycles: two planes under a white sky, seen from above
by an orthographic camera — a Diffuse plane whose colour mixes a checker with a colour ramp
of noise, and a Principled plane whose base colour is a ramp of noise and whose roughness is
a checker mapped to [0.2, 0.7] through Math nodes. Penumbra (the add-on's export, path
tracing) against Cycles at the same settings: the mean of each plane's inner region within
2 % per channel."""

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import scenes  # noqa: E402

N = 48
SPP = 64


def _noise_ramp(tree, tc):
    n = tree.nodes.new("ShaderNodeTexNoise")
    n.inputs["Scale"].default_value = 6.0
    tree.links.new(tc.outputs["Object"], n.inputs["Vector"])
    cr = tree.nodes.new("ShaderNodeValToRGB")
    cr.color_ramp.elements[0].position = 0.35
    cr.color_ramp.elements[0].color = (0.05, 0.15, 0.5, 1)
    cr.color_ramp.elements[1].position = 0.65
    cr.color_ramp.elements[1].color = (0.9, 0.6, 0.1, 1)
    tree.links.new(n.outputs[0], cr.inputs[0])
    return cr.outputs["Color"]


def _plane(name, x, shader):
    bpy.ops.mesh.primitive_plane_add(size=1.0, location=(x, 0, 0))
    obj = bpy.context.active_object
    mat = bpy.data.materials.new(name)
    if bpy.app.version < (5, 0, 0):
        mat.use_nodes = True
    tree = mat.node_tree
    tree.nodes.clear()
    out = tree.nodes.new("ShaderNodeOutputMaterial")
    tc = tree.nodes.new("ShaderNodeTexCoord")
    tree.links.new(shader(tree, tc), out.inputs["Surface"])
    obj.data.materials.append(mat)


def _diffuse(tree, tc):
    ck = tree.nodes.new("ShaderNodeTexChecker")
    ck.inputs["Scale"].default_value = 4.0
    ck.inputs["Color1"].default_value = (0.8, 0.8, 0.8, 1)
    ck.inputs["Color2"].default_value = (0.1, 0.3, 0.1, 1)
    tree.links.new(tc.outputs["UV"], ck.inputs["Vector"])
    mx = tree.nodes.new("ShaderNodeMix")
    mx.data_type = "RGBA"
    mx.inputs["Factor"].default_value = 0.5
    tree.links.new(ck.outputs["Color"], mx.inputs[6])
    tree.links.new(_noise_ramp(tree, tc), mx.inputs[7])
    d = tree.nodes.new("ShaderNodeBsdfDiffuse")
    tree.links.new(mx.outputs[2], d.inputs["Color"])
    return d.outputs[0]


def _principled(tree, tc):
    p = tree.nodes.new("ShaderNodeBsdfPrincipled")
    tree.links.new(_noise_ramp(tree, tc), p.inputs["Base Color"])
    ck = tree.nodes.new("ShaderNodeTexChecker")
    ck.inputs["Scale"].default_value = 3.0
    tree.links.new(tc.outputs["UV"], ck.inputs["Vector"])
    m = tree.nodes.new("ShaderNodeMath")
    m.operation = "MULTIPLY_ADD"
    m.inputs[1].default_value = 0.5
    m.inputs[2].default_value = 0.2
    tree.links.new(ck.outputs["Fac"], m.inputs[0])
    tree.links.new(m.outputs[0], p.inputs["Roughness"])
    return p.outputs[0]


def _scene(engine):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    _plane("diffuse", -0.55, _diffuse)
    _plane("principled", 0.55, _principled)
    scenes.ortho_top_view(scene, engine, N, SPP, seed=3)


def _regions():
    c = (np.arange(N) + 0.5) / N * 2.2 - 1.1
    x, y = np.meshgrid(c, -c)
    inner = np.abs(y) < 0.4
    return {"diffuse": inner & (np.abs(x + 0.55) < 0.4), "principled": inner & (np.abs(x - 0.55) < 0.4)}


@pytest.fixture(scope="module")
def renders(addon, tmp_path_factory):
    d = tmp_path_factory.mktemp("textured")
    return scenes.render_both(_scene, d)


@pytest.mark.parametrize("region", ["diffuse", "principled"])
def test_region_mean_within_2_percent_of_cycles(renders, region):
    m = _regions()[region]
    ours = renders["PENUMBRA"][m].mean(axis=0)
    cyc = renders["CYCLES"][m].mean(axis=0)
    print(region, ours, cyc, ours / cyc - 1)
    assert np.all(np.abs(ours / cyc - 1) < 0.02), f"{region}: penumbra {ours} vs Cycles {cyc}"


def test_the_texture_is_there(renders):
    """The planes are not flat colours: the per-pixel pattern correlates with Cycles'."""
    for region, m in _regions().items():
        a = renders["PENUMBRA"][m][:, 0]
        b = renders["CYCLES"][m][:, 0]
        assert a.std() > 0.05 and np.corrcoef(a, b)[0, 1] > 0.9, region


def _bumped(tree, tc):
    n = tree.nodes.new("ShaderNodeTexNoise")
    n.inputs["Scale"].default_value = 5.0
    tree.links.new(tc.outputs["Object"], n.inputs["Vector"])
    b = tree.nodes.new("ShaderNodeBump")
    b.inputs["Distance"].default_value = 0.1
    tree.links.new(n.outputs[0], b.inputs["Height"])
    d = tree.nodes.new("ShaderNodeBsdfDiffuse")
    d.inputs["Color"].default_value = (0.8, 0.8, 0.8, 1)
    tree.links.new(b.outputs[0], d.inputs["Normal"])
    return d.outputs[0]


def _normal_mapped(tree, tc):
    n = tree.nodes.new("ShaderNodeTexNoise")
    n.inputs["Scale"].default_value = 3.0
    tree.links.new(tc.outputs["Object"], n.inputs["Vector"])
    nm = tree.nodes.new("ShaderNodeNormalMap")
    # measured against Cycles (64 spp): strength 0.3 → 0.08 %, 0.6 → 0.2 %; at 1 the noise
    # colour's normals (z ≈ 0) point into the surface: Cycles renders those black, penumbra
    # bends them back (valid_normal) and is brighter, by design
    nm.inputs["Strength"].default_value = 0.6
    tree.links.new(n.outputs["Color"], nm.inputs["Color"])
    p = tree.nodes.new("ShaderNodeBsdfPrincipled")
    p.inputs["Base Color"].default_value = (0.7, 0.5, 0.3, 1)
    p.inputs["Roughness"].default_value = 0.6
    tree.links.new(nm.outputs[0], p.inputs["Normal"])
    return p.outputs[0]


def _sun_scene(engine):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    _plane("bumped", -0.55, _bumped)
    _plane("normal_mapped", 0.55, _normal_mapped)
    scenes.ortho_top_camera(scene)
    sd = bpy.data.lights.new("sun", "SUN")
    sd.energy = 3.0
    sd.angle = 0.02
    so = bpy.data.objects.new("sun", sd)
    so.rotation_euler = (0.7, 0.0, 0.5)
    scene.collection.objects.link(so)
    scenes.comparison_render(scene, engine, N, SPP)


@pytest.fixture(scope="module")
def sun_renders(addon, tmp_path_factory):
    d = tmp_path_factory.mktemp("bumped")
    return scenes.render_both(_sun_scene, d)


@pytest.mark.parametrize("region", ["diffuse", "principled"])
def test_bump_and_normal_map_like_cycles(sun_renders, region):
    """Bump (left, Diffuse) and Normal Map (right, Principled) under a sun: region means
    within 2 %, the shading pattern correlates with Cycles' per pixel, nothing black."""
    m = _regions()[region]
    ours, cyc = sun_renders["PENUMBRA"][m], sun_renders["CYCLES"][m]
    print(region, ours.mean(0), cyc.mean(0), ours.mean(0) / cyc.mean(0) - 1,
          np.corrcoef(ours[:, 0], cyc[:, 0])[0, 1])
    assert np.all(np.abs(ours.mean(0) / cyc.mean(0) - 1) < 0.02)
    assert ours[:, 0].std() > 0.02 and np.corrcoef(ours[:, 0], cyc[:, 0])[0, 1] > 0.9
    assert ours.min() > 0.0


def _vertex_color_scene(engine):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    bpy.ops.mesh.primitive_plane_add(size=2.0, location=(0, 0, 0))
    obj = bpy.context.active_object
    me = obj.data
    ca = me.color_attributes.new("Col", "FLOAT_COLOR", "CORNER")
    corner = {(-1, -1): (0.9, 0.1, 0.1), (1, -1): (0.1, 0.8, 0.2), (1, 1): (0.1, 0.2, 0.9), (-1, 1): (0.8, 0.8, 0.1)}
    for loop in me.loops:
        co = me.vertices[loop.vertex_index].co
        ca.data[loop.index].color = (*corner[(round(co.x), round(co.y))], 1.0)
    me.color_attributes.render_color_index = 0
    mat = bpy.data.materials.new("vc")
    if bpy.app.version < (5, 0, 0):
        mat.use_nodes = True
    tree = mat.node_tree
    tree.nodes.clear()
    out = tree.nodes.new("ShaderNodeOutputMaterial")
    vc = tree.nodes.new("ShaderNodeVertexColor")
    vc.layer_name = "Col"
    d = tree.nodes.new("ShaderNodeBsdfDiffuse")
    tree.links.new(vc.outputs["Color"], d.inputs["Color"])
    tree.links.new(d.outputs[0], out.inputs["Surface"])
    me.materials.append(mat)
    cd = bpy.data.cameras.new("cam")
    cd.type = "ORTHO"
    cd.ortho_scale = 2.0
    co = bpy.data.objects.new("cam", cd)
    co.location = (0, 0, 3)
    scene.collection.objects.link(co)
    scene.camera = co
    scenes.white_sky(scene, 1.0)
    r = scene.render
    r.engine = engine
    r.resolution_x = r.resolution_y = 32
    r.resolution_percentage = 100
    scenes.exr_output(r)
    scene.view_settings.view_transform = "Standard"
    if engine == "CYCLES":
        scene.cycles.samples = 16
        scene.cycles.use_denoising = False
        scene.cycles.device = "CPU"
    else:
        scene.penumbra.method = "pt"
        scene.penumbra.samples = 16


def test_vertex_colours_like_cycles(addon, tmp_path):
    """A Color Attribute (four corner colours) as a Diffuse colour under a white sky: each
    quadrant's mean within 2 % of Cycles, and the colours really vary."""
    out = scenes.render_both(_vertex_color_scene, tmp_path)
    for qy in (slice(0, 16), slice(16, 32)):
        for qx in (slice(0, 16), slice(16, 32)):
            a = out["PENUMBRA"][qy, qx].mean(axis=(0, 1))
            b = out["CYCLES"][qy, qx].mean(axis=(0, 1))
            print(a, b, a / b - 1)
            assert np.all(np.abs(a / b - 1) < 0.02), (a, b)
    assert out["PENUMBRA"][:, :, 0].std() > 0.1

"""Shader mixes render like Cycles: four planes under a white sky, seen from above by an
orthographic camera — a Mix Shader (fac 0.3) of a Diffuse and a Principled BSDF, a Mix
Shader whose factor is a checker (per hit), an Add Shader of two Diffuse BSDFs, and a Mix
of a Transparent BSDF and a Diffuse one (fac 0.4: coverage 0.4 over the sky). Penumbra
(the add-on's export, path tracing) against Cycles at the same settings: the mean of each
plane's inner region within 2 % per channel; the checker's cells correlate."""

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import scenes  # noqa: E402

N = 48
SPP = 64
POS = {"mix": (-0.55, 0.55), "checker": (0.55, 0.55), "add": (-0.55, -0.55), "transparent": (0.55, -0.55)}


def _diffuse(tree, color):
    d = tree.nodes.new("ShaderNodeBsdfDiffuse")
    d.inputs["Color"].default_value = (*color, 1)
    return d.outputs[0]


def _principled(tree, color, rough):
    p = tree.nodes.new("ShaderNodeBsdfPrincipled")
    p.inputs["Base Color"].default_value = (*color, 1)
    p.inputs["Roughness"].default_value = rough
    return p.outputs[0]


def _mix(tree, fac, a, b):
    m = tree.nodes.new("ShaderNodeMixShader")
    if isinstance(fac, float):
        m.inputs[0].default_value = fac
    else:
        tree.links.new(fac, m.inputs[0])
    tree.links.new(a, m.inputs[1])
    tree.links.new(b, m.inputs[2])
    return m.outputs[0]


def _shader(name, tree, tc):
    if name == "mix":
        return _mix(tree, 0.3, _diffuse(tree, (0.8, 0.3, 0.1)), _principled(tree, (0.2, 0.4, 0.8), 0.4))
    if name == "checker":
        ck = tree.nodes.new("ShaderNodeTexChecker")
        ck.inputs["Scale"].default_value = 3.0
        tree.links.new(tc.outputs["UV"], ck.inputs["Vector"])
        return _mix(tree, ck.outputs["Fac"], _diffuse(tree, (0.1, 0.6, 0.1)),
                    _principled(tree, (0.9, 0.8, 0.7), 0.3))
    if name == "add":
        a = tree.nodes.new("ShaderNodeAddShader")
        tree.links.new(_diffuse(tree, (0.3, 0.2, 0.1)), a.inputs[0])
        tree.links.new(_diffuse(tree, (0.4, 0.4, 0.5)), a.inputs[1])
        return a.outputs[0]
    t = tree.nodes.new("ShaderNodeBsdfTransparent")
    return _mix(tree, 0.4, t.outputs[0], _diffuse(tree, (0.8, 0.8, 0.8)))


def _scene(engine):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    for name, (x, y) in POS.items():
        bpy.ops.mesh.primitive_plane_add(size=1.0, location=(x, y, 0))
        obj = bpy.context.active_object
        mat = bpy.data.materials.new(name)
        if bpy.app.version < (5, 0, 0):
            mat.use_nodes = True
        tree = mat.node_tree
        tree.nodes.clear()
        out = tree.nodes.new("ShaderNodeOutputMaterial")
        tc = tree.nodes.new("ShaderNodeTexCoord")
        tree.links.new(_shader(name, tree, tc), out.inputs["Surface"])
        obj.data.materials.append(mat)
    scenes.ortho_top_view(scene, engine, N, SPP, seed=3)


def _regions():
    c = (np.arange(N) + 0.5) / N * 2.2 - 1.1
    x, y = np.meshgrid(c, -c)
    return {k: (np.abs(x - px) < 0.4) & (np.abs(y - py) < 0.4) for k, (px, py) in POS.items()}


@pytest.fixture(scope="module")
def renders(addon, tmp_path_factory):
    d = tmp_path_factory.mktemp("mix")
    return scenes.render_both(_scene, d)


@pytest.mark.parametrize("region", list(POS))
def test_region_mean_within_2_percent_of_cycles(renders, region):
    m = _regions()[region]
    ours = renders["PENUMBRA"][m].mean(axis=0)
    cyc = renders["CYCLES"][m].mean(axis=0)
    print(region, ours, cyc, ours / cyc - 1)
    assert np.all(np.abs(ours / cyc - 1) < 0.02), f"{region}: penumbra {ours} vs Cycles {cyc}"


def test_checker_factor_is_per_hit(renders):
    m = _regions()["checker"]
    a = renders["PENUMBRA"][m][:, 0]
    b = renders["CYCLES"][m][:, 0]
    assert a.std() > 0.1 and np.corrcoef(a, b)[0, 1] > 0.9


def _view_scene(engine, node):
    """A UV sphere (smooth) seen from above by an orthographic camera under a white sky,
    Mix Shader of a black and a white Diffuse BSDF whose factor is a Fresnel / Layer Weight
    output: the image is the factor (times the sky)."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    bpy.ops.mesh.primitive_uv_sphere_add(segments=96, ring_count=48, radius=1.0)
    obj = bpy.context.active_object
    bpy.ops.object.shade_smooth()
    mat = bpy.data.materials.new("view")
    if bpy.app.version < (5, 0, 0):
        mat.use_nodes = True
    tree = mat.node_tree
    tree.nodes.clear()
    out = tree.nodes.new("ShaderNodeOutputMaterial")
    kind, output, value = node
    n = tree.nodes.new(kind)
    n.inputs[0].default_value = value
    tree.links.new(_mix(tree, n.outputs[output], _diffuse(tree, (0, 0, 0)), _diffuse(tree, (1, 1, 1))),
                   out.inputs["Surface"])
    obj.data.materials.append(mat)
    scenes.ortho_top_view(scene, engine, 32, 16)


@pytest.mark.parametrize("node", [("ShaderNodeFresnel", "Fac", 1.45), ("ShaderNodeLayerWeight", "Fresnel", 0.3),
                                  ("ShaderNodeLayerWeight", "Facing", 0.3)])
def test_view_nodes_match_cycles(addon, tmp_path, node):
    img = {}
    for engine in ("CYCLES", "PENUMBRA"):
        _view_scene(engine, node)
        img[engine] = scenes.render_exr(tmp_path / f"{engine}.exr")[..., 0]
    c = (np.arange(32) + 0.5) / 32 * 2.2 - 1.1
    x, y = np.meshgrid(c, c)
    inner = x * x + y * y < 0.6  # away from the silhouette's partly covered pixels
    a, b = img["PENUMBRA"][inner], img["CYCLES"][inner]
    print(node, a.mean(), b.mean(), np.abs(a - b).max())
    assert abs(a.mean() / b.mean() - 1) < 0.02 and np.abs(a - b).max() < 0.03


def _shadowless_scene(engine):
    """A floor under a tilted sun and, above it, a red quad invisible to shadow rays: Mix
    Shader (fac = Light Path Is Shadow Ray) of a Diffuse and a Transparent BSDF."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    for name, size, z in (("floor", 2.0, 0.0), ("blocker", 0.6, 0.5)):
        bpy.ops.mesh.primitive_plane_add(size=size, location=(0, 0, z))
        obj = bpy.context.active_object
        mat = bpy.data.materials.new(name)
        if bpy.app.version < (5, 0, 0):
            mat.use_nodes = True
        tree = mat.node_tree
        tree.nodes.clear()
        out = tree.nodes.new("ShaderNodeOutputMaterial")
        if name == "floor":
            sh = _diffuse(tree, (0.8, 0.8, 0.8))
        else:
            lp = tree.nodes.new("ShaderNodeLightPath")
            t = tree.nodes.new("ShaderNodeBsdfTransparent")
            sh = _mix(tree, lp.outputs["Is Shadow Ray"], _diffuse(tree, (0.8, 0.1, 0.1)), t.outputs[0])
        tree.links.new(sh, out.inputs["Surface"])
        obj.data.materials.append(mat)
    scenes.ortho_top_camera(scene)
    sd = bpy.data.lights.new("sun", "SUN")
    sd.energy = 3.0
    sd.angle = 0.02
    so = bpy.data.objects.new("sun", sd)
    so.rotation_euler = (0.6, 0.0, 0.0)
    scene.collection.objects.link(so)
    scenes.comparison_render(scene, engine, 32, 16)


def test_light_path_shadow_ray_matches_cycles(addon, tmp_path):
    img = {}
    for engine in ("CYCLES", "PENUMBRA"):
        _shadowless_scene(engine)
        img[engine] = scenes.render_exr(tmp_path / f"{engine}.exr")[..., :3]
    c = (np.arange(32) + 0.5) / 32 * 2.2 - 1.1
    x, y = np.meshgrid(c, -c)
    blocker = (np.abs(x) < 0.15) & (np.abs(y) < 0.15)  # away from the edges (pixel filters differ)
    floor = (np.abs(x) < 0.9) & (np.abs(y) < 0.9) & ~((np.abs(x) < 0.35) & (np.abs(y) < 0.35))
    for name, m in (("blocker", blocker), ("floor", floor)):
        a, b = img["PENUMBRA"][m].mean(axis=0), img["CYCLES"][m].mean(axis=0)
        print(name, a, b)
        assert np.all(np.abs(a / b - 1) < 0.02), f"{name}: penumbra {a} vs Cycles {b}"
    # the floor is evenly lit: no shadow anywhere (the quad is invisible to shadow rays)
    # (green: the red quad's bounce light tints the floor's red channel; away from its edges)
    open_floor = floor & ~((np.abs(x) < 0.45) & (np.abs(y) < 0.45))
    f = img["PENUMBRA"][open_floor][:, 1]
    assert f.min() > 0.95 * f.max(), (f.min(), f.max())

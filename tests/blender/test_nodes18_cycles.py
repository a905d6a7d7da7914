"""Texture Coordinate Camera / Window / Reflection and Geometry Incoming / Backfacing /
Parametric / Pointiness / Random Per Island / flipped normals, through the whole engine,
against Cycles 5.0.1.

Cycles renders an Emission of the graph (1 sample, a 0.01-pixel filter, so each pixel is
the graph at the pixel centre). Penumbra gets the same scene through the add-on's export
(`export_bpy.build_scene`) with the Emission swapped for a Diffuse BSDF of the same colour,
renders one `pt` sample and reads the albedo AOV: the program's base colour at each camera
ray's first hit, computed from the engine's own hit data (camera, ray, mesh islands,
pointiness from Blender's edges) — not from coordinates the test supplies.

A perspective camera looks obliquely at the objects so that Camera, Window, Incoming and
Reflection vary across the image; outputs are mapped into (0, 1) (albedo is clamped)."""

import math

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

import scenes  # noqa: E402

N = 32


def _material(build):
    mat = bpy.data.materials.new("graph")
    if bpy.app.version < (5, 0, 0):
        mat.use_nodes = True
    tree = mat.node_tree
    tree.nodes.clear()
    out = tree.nodes.new("ShaderNodeOutputMaterial")
    em = tree.nodes.new("ShaderNodeEmission")
    em.inputs["Strength"].default_value = 1.0
    tree.links.new(build(tree), em.inputs["Color"])
    tree.links.new(em.outputs[0], out.inputs["Surface"])
    return mat


def _scene(build, geometry):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    mat = _material(build)
    geometry(mat)
    cd = bpy.data.cameras.new("cam")
    cd.lens = 35.0
    co = bpy.data.objects.new("cam", cd)
    co.location = (0.8, -2.0, 1.6)
    scene.collection.objects.link(co)
    scenes.look_at(co, (0.1, 0.0, 0.0))
    scene.camera = co
    w = bpy.data.worlds.new("black")
    if bpy.app.version < (5, 0, 0):
        w.use_nodes = True
    w.node_tree.nodes["Background"].inputs["Color"].default_value = (0, 0, 0, 1)
    scene.world = w
    r = scene.render
    r.engine = "CYCLES"
    r.film_transparent = True  # alpha: which pixel centres see the object
    r.resolution_x = r.resolution_y = N
    r.resolution_percentage = 100
    scenes.exr_output(r)
    scene.cycles.samples = 1
    scene.cycles.filter_width = 0.01
    r.filter_size = 0.01  # the film filter Penumbra's export reads
    scene.cycles.max_bounces = 0
    scene.cycles.use_denoising = False
    scene.cycles.device = "CPU"
    scene.view_settings.view_transform = "Standard"
    return mat


def _ours(mat):
    """The albedo AOV of one pt sample of the scene with Emission → Diffuse."""
    import penumbra
    from blender_addon.export_bpy import build_scene

    tree = mat.node_tree
    em = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeEmission")
    out = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputMaterial")
    d = tree.nodes.new("ShaderNodeBsdfDiffuse")
    tree.links.new(em.inputs["Color"].links[0].from_socket, d.inputs["Color"])
    tree.links.new(d.outputs[0], out.inputs["Surface"])
    tree.nodes.remove(em)
    warnings = []
    dg = bpy.context.evaluated_depsgraph_get()
    ps = build_scene(dg, N, N, warnings.append, {})
    assert not [w for w in warnings if "graph" in w], warnings
    r = penumbra.render(ps, "pt", spp=1, size=(N, N), threads=1)
    return np.asarray(r.aovs["albedo"]), np.asarray(r.aovs["depth"])[..., 0]


def _plane(rot=(0.0, 0.0, 0.0), size=2.6, cuts=0):
    def add(mat):
        bpy.ops.mesh.primitive_plane_add(size=size, location=(0, 0, 0), rotation=rot)
        ob = bpy.context.active_object
        if cuts:
            bpy.ops.object.mode_set(mode="EDIT")
            bpy.ops.mesh.subdivide(number_cuts=cuts)
            bpy.ops.object.mode_set(mode="OBJECT")
        ob.data.materials.append(mat)
    return add


def _islands(mat):
    """One mesh of five separate cubes (islands) plus a plane joined to nothing."""
    objs = []
    for k in range(5):
        bpy.ops.mesh.primitive_cube_add(size=0.5, location=(-1.2 + 0.6 * k, 0.3 * (k % 2), 0.25))
        objs.append(bpy.context.active_object)
    bpy.ops.mesh.primitive_plane_add(size=3.0, location=(0, 0, 0))
    objs.append(bpy.context.active_object)
    bpy.ops.object.select_all(action="DESELECT")
    for o in objs:
        o.select_set(True)
    bpy.context.view_layer.objects.active = objs[0]
    bpy.ops.object.join()
    objs[0].data.materials.append(mat)


def _bumpy(mat):
    """A displaced ico sphere: Pointiness varies from vertex to vertex."""
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=3, radius=1.0, location=(0, 0, 0))
    ob = bpy.context.active_object
    rng = np.random.default_rng(3)
    co = np.empty(len(ob.data.vertices) * 3, dtype=np.float32)
    ob.data.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    co *= (1.0 + 0.15 * rng.random(len(co), dtype=np.float32))[:, None]
    ob.data.vertices.foreach_set("co", co.ravel())
    ob.data.update()
    ob.data.materials.append(mat)


def _shown(node, output, scale=0.5, offset=0.5):
    """`output` of a new `node` mapped to colour v · scale + offset."""
    def build(tree):
        g = tree.nodes.new(node)
        vm = tree.nodes.new("ShaderNodeVectorMath")
        vm.operation = "MULTIPLY_ADD"
        vm.inputs[1].default_value = (scale,) * 3
        vm.inputs[2].default_value = (offset,) * 3
        tree.links.new(g.outputs[output], vm.inputs[0])
        return vm.outputs[0]
    return build


def _grey(node, output, scale=1.0, offset=0.0):
    """A float output as grey v · scale + offset."""
    def build(tree):
        g = tree.nodes.new(node)
        m = tree.nodes.new("ShaderNodeMath")
        m.operation = "MULTIPLY_ADD"
        m.inputs[1].default_value = scale
        m.inputs[2].default_value = offset
        tree.links.new(g.outputs[output], m.inputs[0])
        return m.outputs[0]
    return build


TC, GEO = "ShaderNodeTexCoord", "ShaderNodeNewGeometry"
FLIPPED = (math.pi, 0.0, 0.0)  # the plane turned over: the camera sees its back

CASES = {
    "camera": (_shown(TC, "Camera", 0.12, 0.5), _plane()),
    "window": (_shown(TC, "Window", 0.8, 0.1), _plane()),
    "reflection": (_shown(TC, "Reflection"), _plane()),
    "reflection_sphere": (_shown(TC, "Reflection"), _bumpy),
    "reflection_back": (_shown(TC, "Reflection"), _plane(FLIPPED)),
    "incoming": (_shown(GEO, "Incoming"), _plane()),
    "backfacing_front": (_grey(GEO, "Backfacing", 0.6, 0.2), _plane()),
    "backfacing_back": (_grey(GEO, "Backfacing", 0.6, 0.2), _plane(FLIPPED)),
    "normal_back": (_shown(GEO, "Normal"), _plane(FLIPPED)),
    "true_normal_back": (_shown(GEO, "True Normal"), _plane(FLIPPED)),
    "texcoord_normal_back": (_shown(TC, "Normal"), _plane(FLIPPED)),
    "parametric": (_shown(GEO, "Parametric", 0.8, 0.1), _plane(cuts=2)),
    "random_per_island": (_grey(GEO, "Random Per Island", 0.8, 0.1), _islands),
    # Pointiness stays near 1/2 on a sphere: its deviation × 8
    "pointiness": (_grey(GEO, "Pointiness", 8.0, -3.5), _bumpy),
}


@pytest.mark.parametrize("name", list(CASES))
def test_output_matches_cycles(name, addon, tmp_path):
    build, geometry = CASES[name]
    mat = _scene(build, geometry)
    cyc = scenes.render_exr(tmp_path / f"{name}.exr")
    alpha = cyc[..., 3]
    cyc = cyc[..., :3]
    ours, depth = _ours(mat)
    # pixels whose centre sees the object in both (silhouette pixels can go either way)
    hit = (alpha > 0.999) & np.isfinite(depth) & (depth > 0)
    assert hit.mean() > 0.3, f"{name}: the object covers {hit.mean():.0%} of the image"
    err = np.abs(ours - cyc).max(axis=-1)[hit]
    bad = (err > 2e-3).mean()
    print(f"{name}: max {err.max():.2e}, median {np.median(err):.2e}, >2e-3 {bad:.1%}")
    assert np.isfinite(ours).all()
    assert cyc[hit].std(axis=0).max() > 0.01 or name.startswith(("backfacing", "normal", "true_normal",
                                                                   "texcoord_normal")), \
        f"{name}: the case should vary across the image"
    # Parametric changes by ~0.3 per pixel: the samples' ±0.005-pixel jitter shows
    assert np.median(err) < (1e-3 if name == "parametric" else 1e-4), f"{name}: median error {np.median(err):.2e}"
    # triangle / island edges can fall on either side at a pixel centre
    assert bad <= 0.03, f"{name}: {bad:.1%} of pixels differ by more than 2e-3 (max {err.max():.3f})"

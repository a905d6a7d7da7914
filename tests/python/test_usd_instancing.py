"""USD instancing (instanceable prims, PointInstancer) stays instancing, and time samples
are read at the requested frame."""

import numpy as np
import pytest

pytest.importorskip("pxr")
from penumbra.usd import read_usd  # noqa: E402

TRI = """
        point3f[] points = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]
        int[] faceVertexCounts = [3]
        int[] faceVertexIndices = [0, 1, 2]"""


def world_tris(d):
    """{instance name: world-space vertices [3, 3]} of every single-triangle instance."""
    out = {}
    for inst in d.instances:
        m = d.meshes[inst.mesh]
        p = (inst.transform @ np.c_[m.positions, np.ones(len(m.positions))].T).T[:, :3]
        out[inst.name] = p[m.indices[0]]
    return out


def test_instanceable_prims_share_one_mesh(usda):
    d = read_usd(usda(f"""
def Xform "proto"
{{
    def Mesh "m"
    {{
        double3 xformOp:translate = (0, 0, 1)
        uniform token[] xformOpOrder = ["xformOp:translate"]{TRI}
    }}
}}
def Xform "a" (instanceable = true
    references = </proto>)
{{
    double3 xformOp:translate = (10, 0, 0)
    uniform token[] xformOpOrder = ["xformOp:translate"]
}}
def Xform "b" (instanceable = true
    references = </proto>)
{{
    double xformOp:rotateZ = 90
    double3 xformOp:scale = (2, 2, 2)
    uniform token[] xformOpOrder = ["xformOp:rotateZ", "xformOp:scale"]
}}"""))
    assert not [w for w in d.warnings if "instanc" in w], d.warnings
    # /proto itself (not instanceable) + one shared mesh for /a and /b
    assert len(d.meshes) == 2 and len(d.instances) == 3
    ia, ib = (next(i for i in d.instances if i.name == n) for n in ("/a/m", "/b/m"))
    assert ia.mesh == ib.mesh
    t = world_tris(d)
    np.testing.assert_allclose(t["/a/m"], [[10, 0, 1], [11, 0, 1], [10, 1, 1]], atol=1e-12)
    # rotate 90° about Z after scaling by 2: (x, y, z) -> (-2y, 2x, 2z)
    np.testing.assert_allclose(t["/b/m"], [[0, 0, 2], [0, 2, 2], [-2, 0, 2]], atol=1e-12)


def test_instance_material_binding_is_inherited(usda):
    """Content of a prototype inherits the instance's binding: two bindings, two mesh copies."""
    d = read_usd(usda(f"""
def Material "red"
{{
    token outputs:surface.connect = </red/s.outputs:surface>
    def Shader "s"
    {{
        uniform token info:id = "UsdPreviewSurface"
        color3f inputs:diffuseColor = (1, 0, 0)
        token outputs:surface
    }}
}}
def Material "blue"
{{
    token outputs:surface.connect = </blue/s.outputs:surface>
    def Shader "s"
    {{
        uniform token info:id = "UsdPreviewSurface"
        color3f inputs:diffuseColor = (0, 0, 1)
        token outputs:surface
    }}
}}
def Scope "protos"
{{
    token visibility = "invisible"
    def Xform "p"
    {{
        def Mesh "m"
        {{{TRI}
        }}
    }}
}}
def Xform "r1" (instanceable = true
    prepend apiSchemas = ["MaterialBindingAPI"]
    references = </protos/p>)
{{
    rel material:binding = </red>
}}
def Xform "r2" (instanceable = true
    prepend apiSchemas = ["MaterialBindingAPI"]
    references = </protos/p>)
{{
    rel material:binding = </red>
}}
def Xform "b1" (instanceable = true
    prepend apiSchemas = ["MaterialBindingAPI"]
    references = </protos/p>)
{{
    rel material:binding = </blue>
}}"""))
    by = {i.name: i for i in d.instances}
    assert set(by) == {"/r1/m", "/r2/m", "/b1/m"}
    assert by["/r1/m"].mesh == by["/r2/m"].mesh != by["/b1/m"].mesh

    def color(name):
        k = int(d.meshes[by[name].mesh].material_ids[0])
        return d.materials[k][1]["base_color"]

    assert color("/r1/m") == pytest.approx([1, 0, 0]) and color("/b1/m") == pytest.approx([0, 0, 1])


POINT_INSTANCER = f"""
def PointInstancer "pi"
{{
    double3 xformOp:translate = (0, 0, 5)
    uniform token[] xformOpOrder = ["xformOp:translate"]
    rel prototypes = [</pi/protos/tri>, </pi/protos/pair>]
    int[] protoIndices = [0, 1, 0, 1]
    point3f[] positions = [(0, 0, 0), (10, 0, 0), (20, 0, 0), (30, 0, 0)]
    quath[] orientations = [(1, 0, 0, 0), (1, 0, 0, 0), (0.70710678, 0, 0, 0.70710678), (1, 0, 0, 0)]
    float3[] scales = [(1, 1, 1), (1, 1, 1), (3, 3, 3), (1, 1, 1)]
    int64[] invisibleIds = [3]
    def Scope "protos"
    {{
        def Mesh "tri"
        {{
            double3 xformOp:translate = (0, 0, 1)
            uniform token[] xformOpOrder = ["xformOp:translate"]{TRI}
        }}
        def Xform "pair"
        {{
            def Mesh "left"
            {{{TRI}
            }}
            def Mesh "right"
            {{
                double3 xformOp:translate = (2, 0, 0)
                uniform token[] xformOpOrder = ["xformOp:translate"]{TRI}
            }}
        }}
    }}
}}"""


def test_point_instancer_places_prototypes(usda):
    d = read_usd(usda(POINT_INSTANCER))
    assert not [w for w in d.warnings if "/pi" in w], d.warnings
    # three prototype meshes, read once each; instance 3 is invisible
    assert len(d.meshes) == 3
    t = world_tris(d)
    assert set(t) == {"/pi[0]", "/pi[1]/left", "/pi[1]/right", "/pi[2]"}
    # instance 0: the prototype root's own translate (0,0,1) is the most local transform
    np.testing.assert_allclose(t["/pi[0]"], [[0, 0, 6], [1, 0, 6], [0, 1, 6]], atol=1e-6)
    np.testing.assert_allclose(t["/pi[1]/left"], [[10, 0, 5], [11, 0, 5], [10, 1, 5]], atol=1e-6)
    np.testing.assert_allclose(t["/pi[1]/right"], [[12, 0, 5], [13, 0, 5], [12, 1, 5]], atol=1e-6)
    # instance 2: local (x, y, z+1) scaled by 3, rotated 90° about Z, moved to (20, 0, 5)
    # (orientations are half precision: 0.70710678 is stored as 0.70703)
    np.testing.assert_allclose(t["/pi[2]"], [[20, 0, 8], [20, 3, 8], [17, 0, 8]], atol=2e-3)
    # the two instances of prototype 0 share its mesh
    by = {i.name: i.mesh for i in d.instances}
    assert by["/pi[0]"] == by["/pi[2]"]


def test_point_instancer_bad_indices_name_the_prim(usda):
    body = POINT_INSTANCER.replace("int[] protoIndices = [0, 1, 0, 1]", "int[] protoIndices = [0, 1, 0, 7]")
    with pytest.raises(ValueError, match=r"/pi: protoIndices out of range"):
        read_usd(usda(body))


def test_point_instancer_renders_like_flattened_copies(usda):
    """The instanced scene and the same triangles written out flat give the same image."""
    pytest.importorskip("penumbra._core")
    import penumbra

    light = """
def SphereLight "lamp"
{
    float inputs:intensity = 300
    float inputs:radius = 0.5
    double3 xformOp:translate = (15, -4, 12)
    uniform token[] xformOpOrder = ["xformOp:translate"]
}
def Camera "cam"
{
    float focalLength = 20
    float horizontalAperture = 36
    double3 xformOp:translate = (15, -30, 10)
    double3 xformOp:rotateXYZ = (70, 0, 0)
    uniform token[] xformOpOrder = ["xformOp:translate", "xformOp:rotateXYZ"]
}"""
    inst = read_usd(usda(POINT_INSTANCER + light, name="inst.usda"))
    flat = []
    for name, tri in world_tris(inst).items():
        pts = ", ".join(f"({x:.9g}, {y:.9g}, {z:.9g})" for x, y, z in tri)
        flat.append(f'def Mesh "m{len(flat)}"\n{{\n    point3f[] points = [{pts}]\n'
                    f'    int[] faceVertexCounts = [3]\n    int[] faceVertexIndices = [0, 1, 2]\n}}')
    flat_d = read_usd(usda("\n".join(flat) + light, name="flat.usda"))
    imgs = [penumbra.render(d.build(), method="pt", spp=16, size=(32, 32), seed=3).image for d in (inst, flat_d)]
    assert imgs[0].mean() > 1e-3  # something is lit
    np.testing.assert_allclose(imgs[0], imgs[1], rtol=2e-3, atol=2e-4)


def test_time_samples_read_at_frame(usda):
    path = usda(f"""
def Mesh "m"
{{
    double3 xformOp:translate.timeSamples = {{1: (0, 0, 0), 10: (9, 0, 0)}}
    uniform token[] xformOpOrder = ["xformOp:translate"]{TRI}
}}""".replace("#usda 1.0", "#usda 1.0"))
    text = path.read_text().replace("(\n", "(\n    startTimeCode = 1\n    endTimeCode = 10\n", 1)
    path.write_text(text)

    def x0(frame=None):
        return world_tris(read_usd(path, frame))["/m"][0, 0]

    assert x0() == pytest.approx(0.0)  # the start time code
    assert x0(10) == pytest.approx(9.0)
    assert x0(5.5) == pytest.approx(4.5)  # linear interpolation between samples
    with pytest.raises(ValueError, match="frame must be a finite number"):
        read_usd(path, float("nan"))


def test_cli_frame_option(usda, tmp_path):
    pytest.importorskip("penumbra._core")
    from penumbra import cli

    path = usda(f"""
def Mesh "m"
{{
    double3 xformOp:translate.timeSamples = {{1: (0, 0, 0), 10: (9, 0, 0)}}
    uniform token[] xformOpOrder = ["xformOp:translate"]{TRI}
}}""")
    assert cli.main(["info", str(path), "--frame", "10", "--json"]) == 0

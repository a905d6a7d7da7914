"""Catmull–Clark subdivision of USD meshes (penumbra.usd_subdiv): convergence toward the limit
surface of a cube, boundary rules, primvars carried through the refinement, a hole-free render."""

import copy

import numpy as np
import pytest

pytest.importorskip("pxr")

import penumbra  # noqa: E402
from penumbra.usd import read_usd  # noqa: E402
from penumbra.usd_subdiv import refine, vertex_normals  # noqa: E402

CUBE_P = np.array([(-1, -1, -1), (1, -1, -1), (1, 1, -1), (-1, 1, -1),
                   (-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1)], float)
CUBE_C = np.full(6, 4)
CUBE_I = np.array([0, 3, 2, 1, 4, 5, 6, 7, 0, 1, 5, 4, 1, 2, 6, 5, 2, 3, 7, 6, 3, 0, 4, 7])


def area(points, counts, fvi):
    start = np.cumsum(counts) - counts
    total = 0.0
    for s, n in zip(start, counts):
        p = points[fvi[s:s + n]]
        total += 0.5 * np.linalg.norm(sum(np.cross(p[i], p[(i + 1) % n]) for i in range(n)))
    return total


def limit_point(r, v):
    """Catmull–Clark limit position of vertex v of a quad mesh: (n² P + 4 Σ e + Σ f) / (n (n + 5))."""
    start = np.cumsum(r.counts) - r.counts
    edges, diag = set(), set()
    n = 0
    for s, c in zip(start, r.counts):
        f = list(r.fvi[s:s + c])
        if v in f:
            n += 1
            i = f.index(v)
            edges |= {f[(i + 1) % 4], f[(i - 1) % 4]}
            diag.add(f[(i + 2) % 4])
    P = r.points
    return (n * n * P[v] + 4 * P[list(edges)].sum(0) + P[list(diag)].sum(0)) / (n * (n + 5))


def test_cube_converges_to_its_limit_surface():
    areas, corner_err = [], []
    for level in range(1, 6):
        r = refine(CUBE_P, CUBE_C, CUBE_I, level)
        assert len(r.counts) == 6 * 4 ** level and (r.counts == 4).all()
        # convex hull: inside the cage; and outside the sphere through the limit corners' cube
        assert np.abs(r.points).max() <= 1.0 + 1e-12
        assert np.abs(r.points).max(axis=1).min() >= 0.5 - 1e-9
        areas.append(area(r.points, r.counts, r.fvi))
        # vertex 0 stays the corner's descendant; the limit of a cube corner is (-1/2)^3
        corner_err.append(np.abs(r.points[0] - (-0.5)).max())
    assert all(a > b for a, b in zip(areas, areas[1:])), areas  # area decreases toward the limit
    d = np.diff(areas)
    assert all(abs(x) > abs(y) for x, y in zip(d, d[1:])), d  # and converges
    assert all(a > b for a, b in zip(corner_err, corner_err[1:])), corner_err
    assert corner_err[-1] < 1e-4  # (1/6)^level: 4.3e-5 at level 5
    # every vertex of a fine level lies close to its own limit position
    r = refine(CUBE_P, CUBE_C, CUBE_I, 4)
    lim = np.array([limit_point(r, v) for v in range(0, len(r.points), 97)])
    assert np.abs(lim - r.points[::97]).max() < 5e-3
    # the corner's limit from the level-1 mesh (the formula) agrees with refining far
    r1 = refine(CUBE_P, CUBE_C, CUBE_I, 1)
    np.testing.assert_allclose(limit_point(r1, 0), [-0.5] * 3, atol=1e-12)


def test_open_grid_boundary_rules_and_face_varying_uv():
    # a flat 2×1 quad strip: boundary vertices stay on the plane's border, corners stay
    P = np.array([(0, 0, 0), (1, 0, 0), (2, 0, 0), (0, 1, 0), (1, 1, 0), (2, 1, 0)], float)
    C, Ix = np.array([4, 4]), np.array([0, 1, 4, 3, 1, 2, 5, 4])
    r = refine(P, C, Ix, 2)
    assert np.abs(r.points[:, 2]).max() == 0.0
    np.testing.assert_array_equal(r.points[[0, 2, 3, 5]], P[[0, 2, 3, 5]])  # corners fixed
    assert r.points[:, 0].min() == 0.0 and r.points[:, 0].max() == 2.0
    assert r.points[:, 1].min() == 0.0 and r.points[:, 1].max() == 1.0
    # faceVarying uv: bilinear within each face; uniform from the parent face
    uv = P[Ix, :2] / [2.0, 1.0]
    fv, interp = r.primvar(uv, "faceVarying", "uv", print)
    assert interp == "faceVarying" and fv.shape == (len(r.fvi), 2)
    u, _ = r.primvar(np.array([[7.0], [9.0]]), "uniform", "id", print)
    np.testing.assert_array_equal(u[:, 0], np.where(r.parent == 0, 7.0, 9.0))
    # on this strip uv is an affine function of the cage, and bilinear interpolation keeps it at
    # the refined corners' *bilinear* positions (r.points are smoothed: compare with bilinear)
    rb = refine(P, C, Ix, 2, bilinear=True)
    np.testing.assert_allclose(fv, rb.points[rb.fvi, :2] / [2.0, 1.0], atol=1e-12)
    vx, _ = r.primvar(P[:, :1], "vertex", "x", print)  # vertex primvars use the point stencils
    np.testing.assert_allclose(vx[:, 0], r.points[:, 0])


def test_normals_point_out_of_the_cube():
    r = refine(CUBE_P, CUBE_C, CUBE_I, 2)
    n = vertex_normals(r.points, r.counts, r.fvi)
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-9)
    assert (np.sum(n * r.points, axis=1) > 0.5 * np.linalg.norm(r.points, axis=1)).all()


CUBE_USDA = """
def Mesh "cube" (prepend apiSchemas = ["MaterialBindingAPI"])
{{
    uniform token subdivisionScheme = "{scheme}"
    point3f[] points = [(-1,-1,-1), (1,-1,-1), (1,1,-1), (-1,1,-1), (-1,-1,1), (1,-1,1), (1,1,1), (-1,1,1)]
    int[] faceVertexCounts = [4, 4, 4, 4, 4, 4]
    int[] faceVertexIndices = [0,3,2,1, 4,5,6,7, 0,1,5,4, 1,2,6,5, 2,3,7,6, 3,0,4,7]
    texCoord2f[] primvars:st = [(0,0),(0,1),(1,1),(1,0), (0,0),(1,0),(1,1),(0,1), (0,0),(1,0),(1,1),(0,1),
                                (0,0),(1,0),(1,1),(0,1), (0,0),(1,0),(1,1),(0,1), (0,0),(1,0),(1,1),(0,1)] (
        interpolation = "faceVarying"
    )
    normal3f[] normals = [(0, 0, 1)] (interpolation = "constant")
}}
"""


@pytest.mark.parametrize("scheme, level, faces", [
    ("catmullClark", 2, 96), ("catmullClark", 0, 6), ("none", 2, 6), ("bilinear", 1, 24), ("loop", 1, 24)])
def test_loader_subdivides_by_scheme_and_level(usda, scheme, level, faces):
    d = read_usd(usda(CUBE_USDA.format(scheme=scheme)), subdivision_level=level)
    (m,) = d.meshes
    assert len(m.indices) == 2 * faces
    assert m.uvs.shape == (2 * faces, 3, 2) and m.uvs.min() >= 0.0 and m.uvs.max() <= 1.0
    if scheme == "loop":
        assert any("loop subdivision needs triangles" in w and "/cube" in w for w in d.warnings)
    if faces > 6 and scheme != "bilinear":
        # recomputed normals (the authored constant (0, 0, 1) is dropped), outward
        assert np.sum(m.normals * m.positions, axis=1).min() > 0.0


def test_bad_level_is_an_error(usda):
    with pytest.raises(ValueError, match="subdivision_level"):
        read_usd(usda(CUBE_USDA.format(scheme="catmullClark")), subdivision_level=9)


def test_subdivided_cube_renders_without_holes(usda):
    d = copy.copy(read_usd(usda(CUBE_USDA.format(scheme="catmullClark")), subdivision_level=3))
    d.materials = [(n, {"type": "diffuse", "base_color": [0.0, 0.0, 0.0]}) for n, _ in d.materials]
    d.environment = {"color": [1.0, 1.0, 1.0]}
    m = np.eye(4)
    m[:3, 3] = [0.0, 0.0, 5.0]
    d.camera = {"type": "pinhole", "transform": m, "fov": 30.0, "fov_axis": "x"}
    img = penumbra.render(d.build(), "pt", spp=4, size=(48, 48), seed=3, settings={"max_depth": 2}).image
    assert np.isfinite(img).all()
    mask = img[..., :3].mean(axis=2) < 0.5
    # the limit of the cube seen along z is a rounded square of half-width ≈ 0.8 (between the
    # corners' 0.5 at depth and the faces' 1): coverage between those squares' images
    half = np.tan(np.radians(15.0)) * 4.0  # the image's half-width at the front face's depth
    lo, hi = (0.5 / half) ** 2 * 0.8, (1.0 / half) ** 2
    assert lo < mask.mean() < hi, mask.mean()
    # no holes: every row and column of the silhouette is one run of object pixels
    for line in list(mask) + list(mask.T):
        idx = np.flatnonzero(line)
        if len(idx):
            assert idx[-1] - idx[0] + 1 == len(idx)


CUBE_EDGES = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4), (0, 4), (1, 5), (2, 6), (3, 7)]


def test_creases():
    # every edge infinitely sharp: the cube stays a cube (every point on its surface)
    r = refine(CUBE_P, CUBE_C, CUBE_I, 3, creases={e: 10.0 for e in CUBE_EDGES})
    np.testing.assert_allclose(np.abs(r.points).max(axis=1), 1.0, atol=1e-12)
    assert abs(area(r.points, r.counts, r.fvi) - 24.0) < 1e-9
    # the top face's four edges sharp: the top face stays flat at z = 1 (its 5 × 5 grid at level 2)
    r = refine(CUBE_P, CUBE_C, CUBE_I, 2, creases={e: np.inf for e in CUBE_EDGES[4:8]})
    assert r.points[:, 2].max() == 1.0 and np.sum(r.points[:, 2] == 1.0) == 25
    # semi-sharp: sharpness 1 and 2 lie between the smooth limit and the cube, in order
    areas = [area(*(lambda q: (q.points, q.counts, q.fvi))(
        refine(CUBE_P, CUBE_C, CUBE_I, 4, creases={e: s for e in CUBE_EDGES}))) for s in (0.0, 0.5, 1.0, 2.0)]
    assert all(a < b for a, b in zip(areas, areas[1:])) and areas[-1] < 24.0, areas
    # a corner of sharpness 10 stays put; the other corners move
    r = refine(CUBE_P, CUBE_C, CUBE_I, 3, corners={6: 10.0})
    np.testing.assert_array_equal(r.points[6], CUBE_P[6])
    assert np.abs(r.points[0] - CUBE_P[0]).max() > 0.4


def test_loader_reads_creases_and_warns_on_bad_ones(usda):
    crease = """
    int[] creaseIndices = [4, 5, 6, 7, 4]
    int[] creaseLengths = [5]
    float[] creaseSharpnesses = [10]
"""
    body = CUBE_USDA.format(scheme="catmullClark").replace("    normal3f[] normals", crease + "    normal3f[] normals")
    d = read_usd(usda(body), subdivision_level=2)
    p = d.meshes[0].positions
    assert p[:, 2].max() == 1.0 and np.sum(p[:, 2] == 1.0) == 25
    bad = body.replace("int[] creaseLengths = [5]", "int[] creaseLengths = [7]")
    d = read_usd(usda(bad), subdivision_level=2)
    assert any("/cube" in w and "creases ignored" in w for w in d.warnings), d.warnings
    assert d.meshes[0].positions[:, 2].max() < 0.9


OCTA_P = np.array([(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)], float)
OCTA_I = np.array([0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5])


def loop_limit(r, v):
    """Loop's limit position: (1 − n χ) P + χ Σ neighbours, χ = 1 / (3 / (8 β) + n)."""
    tri = r.fvi.reshape(-1, 3)
    nb = set(tri[(tri == v).any(axis=1)].reshape(-1)) - {v}
    n = len(nb)
    beta = (0.625 - (0.375 + 0.25 * np.cos(2 * np.pi / n)) ** 2) / n
    chi = 1.0 / (3.0 / (8.0 * beta) + n)
    return (1 - n * chi) * r.points[v] + chi * r.points[list(nb)].sum(0)


def test_loop_octahedron_converges_to_its_limit():
    from penumbra.usd_subdiv_loop import refine_loop

    areas = []
    for level in range(1, 6):
        r = refine_loop(OCTA_P, np.full(8, 3), OCTA_I, level)
        assert len(r.counts) == 8 * 4 ** level and (r.counts == 3).all()
        assert np.abs(r.points).sum(axis=1).max() <= 1.0 + 1e-12  # inside the octahedron
        areas.append(area(r.points, r.counts, r.fvi))
    assert all(a > b for a, b in zip(areas, areas[1:])), areas
    want = loop_limit(refine_loop(OCTA_P, np.full(8, 3), OCTA_I, 1), 0)
    far = refine_loop(OCTA_P, np.full(8, 3), OCTA_I, 6).points[0]
    np.testing.assert_allclose(far, want, atol=2e-5)  # 4.4e-6 measured (0.011 at level 2)
    n = vertex_normals(r.points, r.counts, r.fvi)
    assert (np.sum(n * r.points, axis=1) > 0).all()


def test_loader_loop_on_triangles(usda):
    pts = ", ".join(f"({x:g}, {y:g}, {z:g})" for x, y, z in OCTA_P)
    idx = ", ".join(str(i) for i in OCTA_I)
    body = f"""
def Mesh "octa"
{{
    uniform token subdivisionScheme = "loop"
    point3f[] points = [{pts}]
    int[] faceVertexCounts = [3, 3, 3, 3, 3, 3, 3, 3]
    int[] faceVertexIndices = [{idx}]
    texCoord2f[] primvars:st = [{", ".join(["(0, 0), (1, 0), (0, 1)"] * 8)}] (interpolation = "faceVarying")
}}
"""
    d = read_usd(usda(body), subdivision_level=2)
    (m,) = d.meshes
    assert len(m.indices) == 8 * 16 and not [w for w in d.warnings if "/octa" in w], d.warnings
    assert m.uvs.shape == (128, 3, 2) and m.uvs.min() >= 0 and m.uvs.max() <= 1


def test_smooth_face_varying_follows_its_own_topology():
    # a 2 × 2 grid with shared uvs = (x, y) / 2: smooth uv is Catmull–Clark of the uv mesh, which
    # has the same topology and boundaries as the positions: uv = refined (x, y) / 2 exactly
    xs, ys = np.meshgrid(np.arange(3.0), np.arange(3.0))
    P = np.stack([xs.ravel(), ys.ravel(), np.zeros(9)], axis=1)
    I = np.array([[j * 3 + i, j * 3 + i + 1, j * 3 + i + 4, j * 3 + i + 3] for j in range(2) for i in range(2)]).ravel()
    P[4] = [1.3, 0.8, 0.7]  # the centre moved (and raised): uv is not affine over the cage
    r = refine(P, np.full(4, 4), I, 2)
    r.fvar = "cornersPlus1"
    uv = P[I, :2] / 2.0
    fv, _ = r.primvar(uv, "faceVarying", "st", print)
    np.testing.assert_allclose(fv, r.points[r.fvi, :2] / 2.0, atol=1e-12)
    r.fvar = "all"
    lin, _ = r.primvar(uv, "faceVarying", "st", print)
    assert np.abs(lin - fv).max() > 0.01  # bilinear differs (corner stencils)
    # a seam: the right column's uvs are an island of their own (offset by 10): its corners stay
    uv2 = uv.copy()
    right = np.isin(np.repeat(np.arange(4), 4), [1, 3])
    uv2[right] += 10.0
    r.fvar = "cornersPlus1"
    fv2, _ = r.primvar(uv2, "faceVarying", "st", print)
    island = fv2[:, 0] > 5.0
    assert island.sum() == fv2.shape[0] // 2  # the children of the right column's faces
    np.testing.assert_allclose(fv2[island].min(axis=0), [10.5, 10.0], atol=1e-12)  # its corner (1, 0)/2 + 10 stays
    np.testing.assert_allclose(fv2[~island].min(axis=0), [0.0, 0.0], atol=1e-12)  # and (0, 0)
    # the seam is a boundary of both islands: the same curve on both sides (offset by 10)
    a = np.unique(np.round(fv2[~island][np.abs(fv2[~island, 0] - 0.55) < 0.1], 12), axis=0)
    b = np.unique(np.round(fv2[island][np.abs(fv2[island, 0] - 10.55) < 0.1] - 10.0, 12), axis=0)
    assert len(a) >= 3 and {tuple(x) for x in a} & {tuple(x) for x in b}


def test_cli_subdivision_level(usda, capsys):
    import json

    from penumbra.cli import main

    path = usda(CUBE_USDA.format(scheme="catmullClark"))
    assert main(["info", str(path), "--subdivision-level", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["triangles"] == 48
    assert main(["info", str(path), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["triangles"] == 192  # the default level 2
    assert main(["info", str(path), "--subdivision-level", "9"]) == 2
    assert "--subdivision-level must be in 0..6" in capsys.readouterr().err


def test_subsets_and_holes_follow_their_parent_faces(usda):
    body = CUBE_USDA.format(scheme="catmullClark").replace(
        '    normal3f[] normals = [(0, 0, 1)] (interpolation = "constant")',
        '''    int[] holeIndices = [5]
    def GeomSubset "top" (prepend apiSchemas = ["MaterialBindingAPI"])
    {
        uniform token elementType = "face"
        uniform token familyName = "materialBind"
        int[] indices = [0, 1]
        rel material:binding = </red>
    }''') + """
def Material "red"
{
    token outputs:surface.connect = </red/s.outputs:surface>
    def Shader "s"
    {
        uniform token info:id = "UsdPreviewSurface"
        color3f inputs:diffuseColor = (1, 0, 0)
        token outputs:surface
    }
}
"""
    d = read_usd(usda(body), subdivision_level=1)
    (m,) = d.meshes
    assert len(m.indices) == 2 * 4 * 5  # face 5 is a hole: its 4 children are dropped
    names = [d.materials[int(k)][0] for k in m.material_ids]
    assert names.count("/red") == 2 * 4 * 2  # faces 0 and 1: 4 quads each, 2 triangles per quad

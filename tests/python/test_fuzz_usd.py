"""Issue #20, part 5: fuzzing of generated USD stages (hypothesis + pxr). Each example authors
a stage of a few prims with wrong attribute types, missing relationship targets, reference and
payload cycles, instancing loops and absurd values (NaN / 1e38 points, negative counts,
faceVertexCounts that do not match the indices, huge subdivision levels, empty meshes), then
loads it with ``penumbra.load_usd`` and renders what it accepts. Every stage gives a scene that
renders to finite pixels, or a clear error (ValueError, TypeError, OverflowError,
NotImplementedError) that names the prim or the file — never a panic (an internal error), a
crash or a hang (each example has a 60 s alarm). A bounded run here (PENUMBRA_FUZZ_EXAMPLES,
default 40); `make fuzz` runs 2000."""

import math
import os
import signal

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
pxr = pytest.importorskip("pxr")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from pxr import Gf, Sdf, Usd, UsdGeom, UsdLux, UsdShade, Vt  # noqa: E402

import penumbra  # noqa: E402
import penumbra.usd  # noqa: E402

EXAMPLES = int(os.environ.get("PENUMBRA_FUZZ_EXAMPLES", "40"))
FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize=True,
                suppress_health_check=list(HealthCheck))
CLEAR = (ValueError, TypeError, OverflowError, NotImplementedError)

absurd = st.sampled_from([0.0, -0.0, 1e-38, 1e38, -1e38, 3.4e38, float("nan"), float("inf"), -1.0, 0.5, 2.0])
ints = st.sampled_from([0, 1, 2, 3, 4, -1, -7, 2**31 - 1, -2**31, 1000])


@st.composite
def mesh_spec(draw):
    n = draw(st.integers(0, 6))
    pts = [[draw(st.one_of(absurd, st.floats(-2, 2, width=32))) for _ in range(3)] for _ in range(n)]
    counts = draw(st.lists(ints, max_size=4))
    indices = draw(st.lists(ints, max_size=12))
    return dict(
        points=pts, counts=counts, indices=indices,
        points_type=draw(st.sampled_from(["point3f[]", "float[]", "string", "int[]", "double3[]"])),
        subdiv=draw(st.sampled_from([None, "none", "catmullClark", "loop", "bilinear", "bogus"])),
        level=draw(st.sampled_from([None, 0, 1, 3, 12, 64, -2, 2**31 - 1])),
        normals=draw(st.sampled_from([None, "short", "nan", "string"])),
        color=draw(st.sampled_from([None, "ok", "wrong_type", "nan"])),
        binding=draw(st.sampled_from([None, "missing", "not_a_material", "self"])),
        xform=draw(st.sampled_from([None, "nan", "huge", "singular", "string"])),
    )


@st.composite
def stage_spec(draw):
    return dict(
        meshes=draw(st.lists(mesh_spec(), min_size=0, max_size=3)),
        light=draw(st.sampled_from([None, "ok", "nan_radius", "huge", "negative", "string_intensity"])),
        camera=draw(st.sampled_from([None, "ok", "zero_focal", "nan", "string_focal"])),
        cycle=draw(st.sampled_from([None, "reference", "payload", "self_reference", "missing_file",
                                    "missing_prim"])),
        instancer=draw(st.sampled_from([None, "ok", "self_proto", "loop", "bad_indices", "nan_positions",
                                        "no_protos"])),
        # load_usd's own subdivision level (refinement of subdivisionScheme meshes)
        level_arg=draw(st.sampled_from([None, 0, 2, 6, 7, 64, -1, 2**40, "3", 1.5])),
    )


def raw(prim, name, tname, value):
    """An attribute of any type, whatever the prim's schema says (authored in the layer)."""
    stage = prim.GetStage()
    spec = stage.GetRootLayer().GetPrimAtPath(prim.GetPath())
    a = Sdf.AttributeSpec(spec, name, tname)
    a.default = value


def _points_attr(prim, kind, pts):
    if kind == "point3f[]":
        UsdGeom.Mesh(prim).CreatePointsAttr(Vt.Vec3fArray([Gf.Vec3f(*p) for p in pts]))
    elif kind == "double3[]":
        raw(prim, "points", Sdf.ValueTypeNames.Double3Array, Vt.Vec3dArray([Gf.Vec3d(*p) for p in pts]))
    elif kind == "float[]":
        raw(prim, "points", Sdf.ValueTypeNames.FloatArray, Vt.FloatArray([c for p in pts for c in p]))
    elif kind == "int[]":
        raw(prim, "points", Sdf.ValueTypeNames.IntArray, Vt.IntArray([len(pts)]))
    else:
        raw(prim, "points", Sdf.ValueTypeNames.String, "not points")


def author(spec, path):
    stage = Usd.Stage.CreateNew(str(path))
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
    world = UsdGeom.Xform.Define(stage, "/World")
    stage.SetDefaultPrim(world.GetPrim())
    mat = UsdShade.Material.Define(stage, "/World/Looks/mat")
    sh = UsdShade.Shader.Define(stage, "/World/Looks/mat/pbs")
    sh.CreateIdAttr("UsdPreviewSurface")
    sh.CreateInput("diffuseColor", Sdf.ValueTypeNames.Color3f).Set(Gf.Vec3f(0.7, 0.7, 0.7))
    mat.CreateSurfaceOutput().ConnectToSource(sh.ConnectableAPI(), "surface")
    for i, m in enumerate(spec["meshes"]):
        mp = f"/World/mesh{i}"
        mesh = UsdGeom.Mesh.Define(stage, mp)
        prim = mesh.GetPrim()
        _points_attr(prim, m["points_type"], m["points"])
        mesh.CreateFaceVertexCountsAttr(Vt.IntArray(m["counts"]))
        mesh.CreateFaceVertexIndicesAttr(Vt.IntArray(m["indices"]))
        if m["subdiv"] is not None:
            mesh.CreateSubdivisionSchemeAttr(m["subdiv"])
        if m["level"] is not None:
            prim.CreateAttribute("refinementLevel", Sdf.ValueTypeNames.Int).Set(m["level"])
            prim.CreateAttribute("primvars:penumbra:subdivisionLevel", Sdf.ValueTypeNames.Int).Set(m["level"])
        n = len(m["points"])
        if m["normals"] == "short":
            mesh.CreateNormalsAttr(Vt.Vec3fArray([Gf.Vec3f(0, 0, 1)] * max(n - 1, 0)))
        elif m["normals"] == "nan":
            mesh.CreateNormalsAttr(Vt.Vec3fArray([Gf.Vec3f(math.nan, 0, 1)] * n))
        elif m["normals"] == "string":
            raw(prim, "normals", Sdf.ValueTypeNames.String, "up")
        if m["color"] == "ok":
            mesh.CreateDisplayColorAttr(Vt.Vec3fArray([Gf.Vec3f(0.2, 0.5, 0.8)]))
        elif m["color"] == "nan":
            mesh.CreateDisplayColorAttr(Vt.Vec3fArray([Gf.Vec3f(math.nan, 1e38, -1)] * max(n, 1)))
        elif m["color"] == "wrong_type":
            raw(prim, "primvars:displayColor", Sdf.ValueTypeNames.Int, 3)
        if m["binding"] is not None:
            rel = prim.CreateRelationship("material:binding")
            target = {"missing": "/World/Looks/nope", "not_a_material": "/World",
                      "self": mp}[m["binding"]]
            rel.SetTargets([Sdf.Path(target)])
            UsdShade.MaterialBindingAPI.Apply(prim)
        elif i == 0:
            UsdShade.MaterialBindingAPI.Apply(prim).Bind(mat)
        if m["xform"] == "nan":
            mesh.AddTranslateOp().Set(Gf.Vec3d(math.nan, 0, 0))
        elif m["xform"] == "huge":
            mesh.AddScaleOp().Set(Gf.Vec3f(1e38, 1e38, 1e38))
        elif m["xform"] == "singular":
            mesh.AddScaleOp().Set(Gf.Vec3f(0, 1, 1))
        elif m["xform"] == "string":
            raw(prim, "xformOp:translate", Sdf.ValueTypeNames.String, "far")
            prim.CreateAttribute("xformOpOrder", Sdf.ValueTypeNames.TokenArray).Set(
                Vt.TokenArray(["xformOp:translate"]))
    light = spec["light"]
    if light is not None:
        sl = UsdLux.SphereLight.Define(stage, "/World/light")
        sl.AddTranslateOp().Set(Gf.Vec3d(0, 0, 3))
        if light == "ok":
            sl.CreateIntensityAttr(50.0)
        elif light == "nan_radius":
            sl.CreateRadiusAttr(math.nan)
        elif light == "huge":
            sl.CreateIntensityAttr(3.4e38)
            sl.CreateExposureAttr(100.0)
        elif light == "negative":
            sl.CreateIntensityAttr(-5.0)
            sl.CreateRadiusAttr(-1.0)
        else:
            raw(sl.GetPrim(), "inputs:intensity", Sdf.ValueTypeNames.String, "bright")
    cam = spec["camera"]
    if cam is not None:
        c = UsdGeom.Camera.Define(stage, "/World/cam")
        c.AddTranslateOp().Set(Gf.Vec3d(0, -5, 1))
        c.AddRotateXOp().Set(80.0)
        if cam == "zero_focal":
            c.CreateFocalLengthAttr(0.0)
        elif cam == "nan":
            c.CreateFocalLengthAttr(math.nan)
            c.CreateClippingRangeAttr(Gf.Vec2f(math.nan, -1))
        elif cam == "string_focal":
            raw(c.GetPrim(), "focalLength", Sdf.ValueTypeNames.String, "long")
    cycle = spec["cycle"]
    if cycle == "reference":
        a = stage.DefinePrim("/World/a", "Xform")
        b = stage.DefinePrim("/World/b", "Xform")
        a.GetReferences().AddInternalReference("/World/b")
        b.GetReferences().AddInternalReference("/World/a")
    elif cycle == "payload":
        stage.DefinePrim("/World/p", "Xform").GetPayloads().AddPayload(str(path), "/World")
    elif cycle == "self_reference":
        stage.DefinePrim("/World/s", "Xform").GetReferences().AddReference(str(path))
    elif cycle == "missing_file":
        stage.DefinePrim("/World/f", "Xform").GetReferences().AddReference("/no/such/file.usda")
    elif cycle == "missing_prim":
        stage.DefinePrim("/World/g", "Xform").GetReferences().AddInternalReference("/Nowhere")
    inst = spec["instancer"]
    if inst is not None:
        pi = UsdGeom.PointInstancer.Define(stage, "/World/inst")
        proto = UsdGeom.Mesh.Define(stage, "/World/inst/protos/tri")
        proto.CreatePointsAttr([Gf.Vec3f(0, 0, 0), Gf.Vec3f(1, 0, 0), Gf.Vec3f(0, 1, 0)])
        proto.CreateFaceVertexCountsAttr([3])
        proto.CreateFaceVertexIndicesAttr([0, 1, 2])
        targets = {"ok": ["/World/inst/protos/tri"], "self_proto": ["/World/inst"],
                   "loop": ["/World/inst/protos/tri", "/World"], "bad_indices": ["/World/inst/protos/tri"],
                   "nan_positions": ["/World/inst/protos/tri"], "no_protos": []}[inst]
        pi.CreatePrototypesRel().SetTargets([Sdf.Path(t) for t in targets])
        pi.CreateProtoIndicesAttr([0, 5, -1] if inst == "bad_indices" else [0, 0])
        pos = [Gf.Vec3f(math.nan, 0, 0)] * 2 if inst == "nan_positions" else [Gf.Vec3f(0, 0, 0), Gf.Vec3f(2, 0, 0)]
        pi.CreatePositionsAttr(pos)
    stage.GetRootLayer().Save()


class Hang(Exception):
    pass


def _alarm(signum, frame):
    raise Hang("no answer within 60 s")


@given(stage_spec())
@FUZZ
def test_generated_stages_give_a_result_or_a_clear_error(tmp_path_factory, spec):
    path = tmp_path_factory.mktemp("usd") / "fuzz.usda"
    author(spec, path)
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(60)
    try:
        try:
            if spec["level_arg"] is None:
                scene, warnings = penumbra.load_usd(str(path))
            else:
                scene, warnings = penumbra.usd.load_usd(str(path), subdivision_level=spec["level_arg"])
        except CLEAR as e:
            msg = str(e)
            assert "internal error" not in msg and "panicked" not in msg, msg
            # names what it is about: a prim path, an attribute or the file
            assert "/World" in msg or "fuzz.usda" in msg or "subdivision_level" in msg, msg
            return
        assert all(isinstance(w, str) for w in warnings)
        try:
            r = penumbra.render(scene, "pt", spp=1, size=(4, 4), threads=2, time=20)
        except CLEAR as e:
            assert "internal error" not in str(e), str(e)
            return
        assert np.isfinite(r.image).all()
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)

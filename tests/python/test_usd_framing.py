"""A stage without a camera renders from a camera that frames its geometry (as usdview does)."""

import copy

import numpy as np
import pytest

pytest.importorskip("pxr")

import penumbra  # noqa: E402
from penumbra.usd import read_usd  # noqa: E402

BOX = """
def Xform "far" {{
    double3 xformOp:translate = ({tx}, {ty}, {tz})
    float3 xformOp:scale = ({sx}, {sy}, {sz})
    uniform token[] xformOpOrder = ["xformOp:translate", "xformOp:scale"]
    def Mesh "box" {{
        point3f[] points = [(-1,-1,-1), (1,-1,-1), (1,1,-1), (-1,1,-1), (-1,-1,1), (1,-1,1), (1,1,1), (-1,1,1)]
        int[] faceVertexCounts = [4, 4, 4, 4, 4, 4]
        int[] faceVertexIndices = [0,3,2,1, 4,5,6,7, 0,1,5,4, 1,2,6,5, 2,3,7,6, 3,0,4,7]
    }}
}}
"""


def coverage(path, size=(48, 36)):
    d = copy.copy(read_usd(path))
    d.materials = [(name, {"type": "diffuse", "base_color": [0.0, 0.0, 0.0]}) for name, _ in d.materials]
    d.environment = {"color": [1.0, 1.0, 1.0]}
    d.lights = []
    img = penumbra.render(d.build(), "pt", spp=2, size=size, seed=1, settings={"max_depth": 1}).image[..., :3]
    assert np.isfinite(img).all()
    return d, img.mean(axis=2) < 0.5


@pytest.mark.parametrize("up, mpu, box", [
    # centimetres, Y-up, 120 m from the origin, 0.74 × 0.06 × 0.22 m
    ("Y", 0.01, dict(tx=5000, ty=-300, tz=12000, sx=37, sy=3, sz=11)),
    # metres, Z-up, a tall thin box far below and beside the origin
    ("Z", 1.0, dict(tx=-40, ty=900, tz=-75, sx=0.2, sy=0.3, sz=4.5)),
])
def test_framing_camera_sees_the_whole_asset(usda, up, mpu, box):
    path = usda(BOX.format(**box), up=up, mpu=mpu)
    d, mask = coverage(path)
    assert any(w.startswith("stage has no camera; rendering from a camera framing the whole stage")
               for w in d.warnings), d.warnings
    frac = mask.mean()
    assert frac > 0.02, frac  # the engine's fixed default camera saw nothing here
    # all of it is in view: no object pixel on the border
    assert not (mask[0].any() or mask[-1].any() or mask[:, 0].any() or mask[:, -1].any())
    # and it is centred
    ys, xs = np.nonzero(mask)
    h, w = mask.shape
    assert abs(xs.mean() - (w - 1) / 2) < 0.15 * w and abs(ys.mean() - (h - 1) / 2) < 0.15 * h
    # the object's extent spans a good part of the image along its long side
    assert max((xs.max() - xs.min() + 1) / w, (ys.max() - ys.min() + 1) / h) > 0.4


def test_cube_fills_a_good_part_of_the_image(usda):
    path = usda(BOX.format(tx=300, ty=-200, tz=50, sx=2, sy=2, sz=2))
    _, mask = coverage(path, size=(32, 32))
    assert 0.15 < mask.mean() < 0.7, mask.mean()


def test_no_geometry_no_camera(usda):
    d = read_usd(usda('def Xform "empty" {}'))
    assert d.camera is None
    assert "stage has no camera (and no geometry to frame)" in d.warnings


def test_framing_uses_the_stage_resolution(usda):
    """With a UsdRender resolution of 64 × 24 (wider than 4:3) the fov is along the smaller side,
    so a tall box stays in view."""
    body = BOX.format(tx=10, ty=20, tz=30, sx=0.3, sy=0.3, sz=3) + """
def RenderSettings "settings"
{
    uniform int2 resolution = (64, 24)
}
"""
    d, mask = coverage(usda(body), size=(64, 24))
    assert d.resolution == (64, 24) and d.camera["fov_axis"] == "y"
    assert mask.mean() > 0.02
    assert not (mask[0].any() or mask[-1].any() or mask[:, 0].any() or mask[:, -1].any())

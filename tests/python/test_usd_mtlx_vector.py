"""MaterialX colour / vector noise (noise2d, noise3d, fractal3d of type color3 / vector3) maps
onto the engine's ``mx_noise``: against a numpy port of MaterialX 1.39's reference GLSL
(``mx_perlin_noise_vec3``: the float noise's lookup3 hash, each channel's gradient from its
own byte of it)."""

import numpy as np
import pytest

pytest.importorskip("pxr")
pytest.importorskip("MaterialX")

import penumbra  # noqa: E402
from test_usd_mtlx import _fade, _grad2, _grad3, _hash  # noqa: E402


def mx_perlin_vec3(p):
    p = np.asarray(p, np.float32)
    i = np.floor(p).astype(np.int64)
    f = (p - i).astype(np.float32)
    w = _fade(f)
    out = []
    for shift in (0, 8, 16):
        ch = lambda h: (h >> np.uint32(shift)) & np.uint32(0xFF)  # noqa: E731
        if p.shape[1] == 2:
            g = {(a, b): _grad2(ch(_hash(i[:, 0] + a, i[:, 1] + b)), f[:, 0] - a, f[:, 1] - b)
                 for a in (0, 1) for b in (0, 1)}
            x0 = g[0, 0] * (1 - w[:, 0]) + g[1, 0] * w[:, 0]
            x1 = g[0, 1] * (1 - w[:, 0]) + g[1, 1] * w[:, 0]
            out.append(0.6616 * (x0 * (1 - w[:, 1]) + x1 * w[:, 1]))
            continue
        g = {(a, b, c): _grad3(ch(_hash(i[:, 0] + a, i[:, 1] + b, i[:, 2] + c)), f[:, 0] - a, f[:, 1] - b,
                               f[:, 2] - c)
             for a in (0, 1) for b in (0, 1) for c in (0, 1)}
        lx = {(b, c): g[0, b, c] * (1 - w[:, 0]) + g[1, b, c] * w[:, 0] for b in (0, 1) for c in (0, 1)}
        ly = {c: lx[0, c] * (1 - w[:, 1]) + lx[1, c] * w[:, 1] for c in (0, 1)}
        out.append(0.9820 * (ly[0] * (1 - w[:, 2]) + ly[1] * w[:, 2]))
    return np.stack(out, -1)


MTLX = """<?xml version="1.0"?>
<materialx version="1.39">
  <{kind} name="n" type="{ty}">
    {inputs}
  </{kind}>
  <standard_surface name="SR" type="surfaceshader">
    <input name="base_color" type="color3" nodename="{out}"/>
  </standard_surface>
  <surfacematerial name="M_n" type="material">
    <input name="surfaceshader" type="surfaceshader" nodename="SR"/>
  </surfacematerial>
  {convert}
</materialx>
"""

AMP = '<input name="amplitude" type="vector3" value="0.4, 0.3, 0.2"/>'
CASES = [
    ("noise3d", "color3", AMP + '<input name="pivot" type="float" value="0.5"/>'),
    ("noise2d", "color3", AMP + '<input name="pivot" type="float" value="0.45"/>'),
    ("noise3d", "vector3", AMP + '<input name="pivot" type="float" value="0.5"/>'),
    ("fractal3d", "color3", AMP + '<input name="octaves" type="integer" value="4"/>'
                                  '<input name="lacunarity" type="float" value="2.1"/>'
                                  '<input name="diminish" type="float" value="0.6"/>'),
]


@pytest.mark.parametrize("kind, ty, inputs", CASES)
def test_mtlx_vector_noise_is_materialx_noise(tmp_path, kind, ty, inputs):
    from penumbra.materials_usd import read_material
    from penumbra.mtlx import mtlx_layer
    from pxr import Usd, UsdShade

    convert = '<convert name="c" type="color3"><input name="in" type="vector3" nodename="n"/></convert>' \
        if ty == "vector3" else ""
    (tmp_path / "n.mtlx").write_text(MTLX.format(kind=kind, ty=ty, inputs=inputs, convert=convert,
                                                 out="c" if convert else "n"))
    stage = Usd.Stage.Open(mtlx_layer(str(tmp_path / "n.mtlx")))
    warnings = []
    mat = read_material(UsdShade.Material(stage.GetPrimAtPath("/MaterialX/Materials/M_n")),
                        Usd.TimeCode.Default(), warnings.append, texture=lambda ref, key: None)
    assert not warnings, warnings
    assert any(n["type"] == "mx_noise" for n in mat["nodes"]), mat["nodes"]
    rng = np.random.default_rng(11)
    obj = rng.uniform(-20, 20, (400, 3)).astype(np.float32)
    uv = rng.uniform(-20, 20, (400, 2)).astype(np.float32)
    got = penumbra.eval_nodes(mat, uv, object=obj)["base_color"]
    amp = np.array([0.4, 0.3, 0.2], np.float32)
    if kind == "noise3d":
        want = mx_perlin_vec3(obj) * amp + 0.5
    elif kind == "noise2d":
        want = mx_perlin_vec3(uv) * amp + 0.45
    else:
        want = sum(0.6 ** i * mx_perlin_vec3(obj * np.float32(2.1 ** i)) for i in range(4)) * amp
    # the channels differ (not one noise repeated)
    assert np.ptp(want, axis=0).min() > 0.1 and np.abs(want[:, 0] - want[:, 1]).max() > 0.05
    err = np.abs(got - want).max()
    print("max error", kind, ty, err)
    np.testing.assert_allclose(got, want, atol=2e-5)

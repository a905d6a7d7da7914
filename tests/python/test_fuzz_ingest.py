"""Issue #20, part 5: property-based fuzzing of scene ingest and settings (hypothesis).
Every input — mesh arrays of any shape, dtype and value, material / light / camera / film /
environment dictionaries with wrong types, unknown keys and absurd values, any method's
settings — gives a result or a clear error (ValueError, TypeError, OverflowError,
NotImplementedError): never a panic (an internal error), a crash or a hang. Whatever is
accepted renders to finite pixels. A bounded run here (PENUMBRA_FUZZ_EXAMPLES, default 40
per property); `make fuzz` runs 2000."""

import math
import os
import time

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import penumbra  # noqa: E402

EXAMPLES = int(os.environ.get("PENUMBRA_FUZZ_EXAMPLES", "40"))
FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize=True,
                suppress_health_check=list(HealthCheck))
CLEAR = (ValueError, TypeError, OverflowError, NotImplementedError)

floats = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=32),
    st.sampled_from([0.0, -0.0, 1e-38, 1e38, -1e38, 1e-45, 3.4e38, float("nan"), float("inf")]),
)
scalars = st.one_of(floats, st.integers(-2**63, 2**64), st.booleans(), st.text(max_size=8), st.none())
values = st.recursive(scalars, lambda c: st.one_of(st.lists(c, max_size=5),
                                                   st.dictionaries(st.text(max_size=6), c, max_size=3)),
                      max_leaves=12)


def arrays(max_rows=8):
    shapes = st.one_of(
        st.tuples(st.integers(0, max_rows), st.sampled_from([1, 2, 3, 4, 9])),
        st.tuples(st.integers(0, max_rows * 3)),
        st.tuples(st.integers(0, 3), st.integers(0, 3), st.integers(0, 3)),
    )
    dtypes = st.sampled_from([np.float32, np.float64, np.int64, np.uint32, np.int32])

    @st.composite
    def arr(draw):
        shape, dt = draw(shapes), draw(dtypes)
        n = int(np.prod(shape))
        if np.issubdtype(dt, np.floating):
            data = draw(st.lists(floats, min_size=n, max_size=n))
        else:
            info = np.iinfo(dt)
            data = draw(st.lists(st.integers(int(info.min), int(info.max)), min_size=n, max_size=n))
        return np.array(data, dtype=dt).reshape(shape)
    return arr()


def finite_render(s, method="pt", **kw):
    r = penumbra.render(s, method, spp=1, size=(4, 4), threads=2, **kw)
    assert np.isfinite(r.image).all()
    return r


def lit(s):
    s.add_light("key", {"type": "point", "position": [0.0, 0.0, 2.0], "intensity": [1, 1, 1]})
    cam = np.eye(4)
    cam[2, 3] = 3.0
    s.set_camera({"transform": cam, "fov": 60})
    return s


@FUZZ
@given(arrays(), arrays(), st.one_of(st.none(), arrays()), st.one_of(st.none(), arrays()),
       st.one_of(st.none(), arrays()))
def test_mesh_arrays(positions, indices, normals, uvs, material_ids):
    s = penumbra.Scene()
    s.add_material("m", {"base_color": [0.5, 0.5, 0.5]})
    try:
        m = s.add_mesh("fuzz", positions, indices, normals=normals, uvs=uvs, material_ids=material_ids)
        s.add_instance(m, np.eye(4), "fuzz")
    except CLEAR:
        return
    finite_render(lit(s))


KEYS = ["type", "base_color", "emission", "roughness", "ior", "metallic", "alpha", "position",
        "intensity", "radiance", "radius", "transform", "width", "height", "direction",
        "irradiance", "angle", "cone_angle", "blend", "fov", "color", "texture", "focus_distance",
        "aperture", "transparent", "filter", "filter_width", "camera_visible"]
TYPES = ["diffuse", "conductor", "dielectric", "principled", "point", "sphere", "rect", "disk",
         "spot", "sun", "distant", "pinhole", "thin_lens", "orthographic", "bogus"]
dicts = st.dictionaries(st.sampled_from(KEYS) | st.text(max_size=5),
                        values | st.sampled_from(TYPES) | st.lists(floats, min_size=3, max_size=3)
                        | st.just(np.eye(4).tolist()), max_size=6)


@FUZZ
@given(st.sampled_from(["material", "light", "camera", "film", "environment"]), dicts)
def test_scene_dicts(kind, d):
    s = penumbra.Scene()
    s.add_material("m", {"base_color": [0.5, 0.5, 0.5]})
    p = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float32)
    m = s.add_mesh("floor", p, np.array([[0, 1, 2], [0, 2, 3]], np.uint32))
    s.add_instance(m, np.eye(4), "floor")
    lit(s)
    add = {"material": lambda: s.add_material("fuzz", d), "light": lambda: s.add_light("fuzz", d),
           "camera": lambda: s.set_camera(d), "film": lambda: s.set_film(d),
           "environment": lambda: s.set_environment(d)}[kind]
    try:
        add()
    except CLEAR:
        return
    finite_render(s)


METHODS = {m["id"]: m for m in penumbra.methods() if m["built"]}


def setting_values(p):
    lo = p.get("min") if p.get("min") is not None else -1e12
    hi = p.get("max") if p.get("max") is not None else 1e12
    if p["type"] == "int":
        return st.integers(int(max(lo, -2**40)) - 2, int(min(hi, 2**40)) + 2)
    if p["type"] == "float":
        return st.floats(lo - 1, hi + 1) | st.sampled_from([float("nan"), math.inf])
    if p["type"] == "bool":
        return st.booleans() | st.integers(0, 2)
    return st.sampled_from(p.get("choices") or ["x"]) | st.text(max_size=4)


@st.composite
def method_settings(draw):
    mid = draw(st.sampled_from(sorted(METHODS)))
    params = METHODS[mid]["params"]
    chosen = draw(st.lists(st.sampled_from(params), max_size=3, unique_by=lambda p: p["name"]))
    return mid, {p["name"]: draw(setting_values(p)) for p in chosen}


@FUZZ
@given(method_settings())
def test_any_settings_give_a_result_or_a_clear_error_within_the_budget(ms):
    mid, sets = ms
    s = penumbra.load_usd(os.path.join(os.path.dirname(__file__), "..", "..", "scenes", "cornell-box.usda"))[0]
    sets.pop("cache_file", None)  # a path: not fuzzed here
    t0 = time.perf_counter()
    try:
        r = penumbra.render(s, mid, time=0.5, size=(8, 8), threads=2, settings=sets)
    except CLEAR:
        return
    secs = time.perf_counter() - t0
    assert np.isfinite(r.image).all(), (mid, sets)
    # T + max(1 s, 10 %), and margin for 2 loaded cores
    assert secs < 4.0, (mid, sets, secs)

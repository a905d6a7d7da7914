"""penumbra.Session from Python: the mesh BVHs built once (a camera move and a transform edit
build none), the same image as a fresh session, Session.cancel from another thread stopping a
render in a phase that sends no events (ic's cache fill), ic's records kept, errors as Python
exceptions."""

import threading

import numpy as np
import pytest

import penumbra


def _box(lo, hi):
    lo, hi = np.array(lo, np.float32), np.array(hi, np.float32)
    p = np.array([[lo[0] if i & 1 == 0 else hi[0], lo[1] if i & 2 == 0 else hi[1],
                   lo[2] if i & 4 == 0 else hi[2]] for i in range(8)], np.float32)
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    tris = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
    return p, np.array(tris, np.uint32)


def _move(x):
    m = np.eye(4)
    m[0, 3] = x
    return m


@pytest.fixture
def cornell():
    """A room (inward box) with a block and a point light; camera inside (z up)."""
    s = penumbra.Scene()
    s.add_material("white", {"base_color": [0.7, 0.7, 0.7]})
    s.add_material("red", {"base_color": [0.7, 0.1, 0.1]})
    p, t = _box([-1, -1, 0], [1, 1, 2])
    room = s.add_mesh("room", p, t[:, ::-1].copy(), material_ids=np.zeros(len(t), np.uint32))
    s.add_instance(room, np.eye(4), "room")
    p, t = _box([-0.3, -0.3, 0], [0.3, 0.3, 0.8])
    block = s.add_mesh("block", p, t, material_ids=np.ones(len(t), np.uint32))
    s.add_instance(block, _move(0.2), "block")
    s.add_light("lamp", {"type": "point", "position": [0.0, 0.0, 1.8], "intensity": [3.0, 3.0, 3.0]})
    s.set_camera(_cam([0.0, -0.95, 1.0], [0.0, 0.0, 0.6]))
    return s


def _cam(eye, target=(0.0, 0.0, 0.0)):
    eye, target = np.array(eye, float), np.array(target, float)
    f = target - eye
    f /= np.linalg.norm(f)
    up = np.array([0.0, 0.0, 1.0]) if abs(f[2]) < 0.99 else np.array([0.0, 1.0, 0.0])
    x = np.cross(f, up)
    x /= np.linalg.norm(x)
    y = np.cross(x, f)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = x, y, -f, eye
    return {"type": "pinhole", "transform": m.tolist(), "fov": 40.0}


def test_camera_and_transform_edits_build_no_mesh_bvh(cornell):
    s = penumbra.Session(cornell)
    assert s.scene is cornell  # the session renders the scene itself, not a copy
    a = s.render("pt", spp=4, size=(24, 24), seed=2)
    meshes = cornell.info()["meshes"]
    assert a.report["session"]["blas_built"] == meshes
    cornell.set_camera(_cam([0.1, -0.9, 1.1], [0.0, 0.0, 0.6]))
    b = s.render("pt", spp=4, size=(24, 24), seed=2)
    cornell.set_instance_transform(1, _move(-0.3))
    c = s.render("pt", spp=4, size=(24, 24), seed=2)
    assert b.report["session"]["blas_built"] == 0 and c.report["session"]["blas_built"] == 0
    assert s.stats == {"renders": 3, "blas_builds": meshes, "cache_resets": 0}
    assert np.abs(b.image - c.image).max() > 0.01
    np.testing.assert_array_equal(c.image, penumbra.Session(cornell).render("pt", spp=4, size=(24, 24), seed=2).image)


def test_cancel_from_another_thread_stops_a_cache_fill(cornell):
    """(The 0.3 s timer only schedules the cancel; what is asserted is the outcome.)"""
    s = penumbra.Session(cornell)
    events = []
    t = threading.Timer(0.3, s.cancel)
    t.start()
    # 8192 rays per record at 256x256: a fill of many seconds; the callback never cancels,
    # so only the session's flag can stop it (the fill's progress ticks reach the callback)
    r = s.render("ic", spp=1, size=(256, 256), settings={"rays": 8192},
                 on_progress=lambda f, info: events.append(f) or True)
    t.join()
    assert r.report["cancelled"] is True
    assert events and max(events) < 1.0, events  # stopped inside the fill
    again = s.render("pt", spp=1, size=(16, 16))
    assert again.report["cancelled"] is False


def test_ic_records_kept_until_the_scene_changes(cornell):
    s = penumbra.Session(cornell)
    kw = dict(spp=2, size=(24, 24), settings={"rays": 64}, seed=1)
    first = s.render("ic", **kw).report["method_stats"]
    second = s.render("ic", **kw).report["method_stats"]
    assert first["fill"][0]["computed"] > 0 and first["kept_records"] == 0
    assert second["fill"][0]["computed"] == 0 and second["kept_records"] == first["records"][0]
    cornell.set_camera(_cam([0.05, -0.9, 1.0], [0.0, 0.0, 0.6]))  # the camera: records kept
    assert s.render("ic", **kw).report["method_stats"]["kept_records"] > 0
    cornell.set_material(0, {"base_color": [0.3, 0.3, 0.3]})  # anything else: dropped
    assert s.render("ic", **kw).report["method_stats"]["kept_records"] == 0
    assert s.stats["cache_resets"] == 1


def test_errors_are_python_exceptions(cornell):
    s = penumbra.Session(cornell)
    with pytest.raises(ValueError, match="unknown|method"):
        s.render("nope", spp=1, size=(8, 8))
    with pytest.raises(ValueError):
        s.render("pt", spp=-1, size=(8, 8))

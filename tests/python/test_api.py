"""The Python API: arrays and dicts in, image/AOVs/report out, callbacks on
the calling thread, cancellation, errors (never a panic), EXR/PNG files."""

import threading

import numpy as np
import pytest

import penumbra
from penumbra import _core


def quad(half=2.0, z=0.0):
    p = np.array([[-half, -half, z], [half, -half, z], [half, half, z], [-half, half, z]], np.float32)
    i = np.array([[0, 1, 2], [0, 2, 3]], np.uint32)
    return p, i


def lit_floor():
    s = penumbra.Scene()
    s.add_material("floor", {"type": "diffuse", "base_color": [0.5, 0.5, 0.5]})
    p, i = quad()
    m = s.add_mesh("floor", p, i)
    s.add_instance(m, np.eye(4), "floor")
    s.add_light("key", {"type": "point", "position": [0.2, 0.1, 1.0], "intensity": [5, 5, 5]})
    cam = np.eye(4)
    cam[2, 3] = 2.0
    s.set_camera({"type": "pinhole", "transform": cam, "fov": 60.0})
    return s


def test_render_returns_image_aovs_report():
    s = lit_floor()
    r = penumbra.render(s, "pt", spp=4, size=(24, 16), seed=1)
    assert r.image.shape == (16, 24, 4) and r.image.dtype == np.float32
    assert np.isfinite(r.image).all()
    assert set(r.aovs) == {"albedo", "normal", "depth", "variance"}
    assert r.aovs["albedo"].shape == (16, 24, 3) and r.aovs["depth"].shape == (16, 24, 1)
    assert np.allclose(r.aovs["normal"][8, 12], [0, 0, 1], atol=1e-5)
    assert abs(r.aovs["depth"][8, 12, 0] - 2.0) < 0.05
    rep = r.report
    for key in ["method", "settings", "scene", "spp", "seconds", "rays", "memory_peak_bytes", "bad_samples", "method_stats"]:
        assert key in rep, key
    assert rep["spp"] == 4 and rep["method"] == "pt"
    assert rep["settings"]["max_depth"] == -1
    assert rep["rays"]["total"] > 16 * 24 * 4
    assert rep["memory_peak_bytes"] > 0
    assert rep["scene"]["triangles"] == 2


def test_top_row_first_and_point_light_brightness():
    # light off-centre toward +y (image top): the top half is brighter
    s = lit_floor()
    s.add_light("top", {"type": "point", "position": [0.0, 1.0, 0.5], "intensity": [20, 20, 20]})
    r = penumbra.render(s, "pt", spp=8, size=(32, 32), settings={"max_depth": 2})
    top, bottom = r.image[:16, :, 0].mean(), r.image[16:, :, 0].mean()
    assert top > 1.5 * bottom


def test_callbacks_run_on_calling_thread_and_cancel():
    s = lit_floor()
    caller = threading.get_ident()
    seen = {"tiles": 0, "progress": 0, "threads": set()}

    def on_tile(x, y, w, h, rgba):
        seen["threads"].add(threading.get_ident())
        assert rgba.shape == (h, w, 4)
        assert 0 <= x and 0 <= y and x + w <= 64 and y + h <= 64
        seen["tiles"] += 1

    def on_progress(fraction, info):
        seen["threads"].add(threading.get_ident())
        assert 0.0 <= fraction <= 1.0 and "spp" in info
        seen["progress"] += 1
        return seen["progress"] < 5  # cancel after a few tiles

    r = penumbra.render(s, "pt", spp=1000, size=(64, 64), settings={"tile_size": 16}, on_tile=on_tile, on_progress=on_progress)
    assert seen["threads"] == {caller}
    assert r.report["cancelled"] is True
    assert r.report["spp_max"] < 1000
    assert np.isfinite(r.image).all()


def test_callback_exception_propagates():
    s = lit_floor()

    def boom(x, y, w, h, rgba):
        raise KeyError("from callback")

    with pytest.raises(KeyError, match="from callback"):
        penumbra.render(s, "pt", spp=4, size=(16, 16), on_tile=boom)


def test_wrong_dtypes_are_converted_and_bad_arrays_rejected():
    s = penumbra.Scene()
    p, i = quad()
    # float64 positions and int64 indices, non-contiguous: converted
    p64 = np.asfortranarray(p.astype(np.float64))
    i64 = i.astype(np.int64)[:, ::-1][:, ::-1]
    assert s.add_mesh("ok", p64, i64) == 0
    assert s.add_mesh("list", p.tolist(), i.tolist()) == 1
    with pytest.raises(ValueError, match='mesh "bad": positions'):
        s.add_mesh("bad", p[:, :2], i)
    with pytest.raises(ValueError, match="out of range"):
        s.add_mesh("bad", p, np.array([[0, 1, 7]]))
    with pytest.raises(ValueError, match="out of range"):
        s.add_mesh("neg", p, np.array([[0, -1, 2]]))
    with pytest.raises(ValueError, match="integer"):
        s.add_mesh("floatidx", p, i.astype(np.float32))
    bad = p.copy()
    bad[1, 2] = np.nan
    with pytest.raises(ValueError, match='mesh "nan".*not finite'):
        s.add_mesh("nan", bad, i)
    with pytest.raises(ValueError, match="empty"):
        s.add_mesh("empty", np.zeros((0, 3), np.float32), np.zeros((0, 3), np.uint32))
    with pytest.raises(ValueError, match="normals"):
        s.add_mesh("n", p, i, normals=np.zeros((5, 3)))
    # per-corner normals and uvs accepted
    s.add_mesh("corner", p, i, normals=np.tile([0, 0, 1.0], (2, 3, 1)), uvs=np.zeros((2, 3, 2)))
    with pytest.raises(ValueError, match="transform"):
        s.add_instance(0, np.eye(3), "i")
    with pytest.raises(ValueError, match="does not exist"):
        s.add_instance(99, np.eye(4), "i")
    with pytest.raises(ValueError, match="unknown key 'colour'"):
        s.add_material("m", {"colour": [1, 1, 1]})
    with pytest.raises(ValueError, match='light "l"'):
        s.add_light("l", {"type": "point"})
    with pytest.raises(ValueError, match="camera"):
        s.set_camera({"fov": 500})


def test_bad_render_arguments():
    s = lit_floor()
    with pytest.raises(ValueError, match="100000x100000"):
        penumbra.render(s, size=(100000, 100000))
    with pytest.raises(ValueError, match="unknown method"):
        penumbra.render(s, "xyz", size=(8, 8))
    with pytest.raises(NotImplementedError, match="not built yet"):
        penumbra.render(s, "mlt", size=(8, 8), settings={"mutation": "veach"}, light_passes=True)
    with pytest.raises(ValueError, match="unknown setting"):
        penumbra.render(s, "pt", size=(8, 8), settings={"bogus": 1})
    with pytest.raises(ValueError, match="crop"):
        penumbra.render(s, "pt", size=(8, 8), crop=(4, 4, 8, 8))
    with pytest.raises(ValueError):
        penumbra.render(s, "pt", size=(-8, 8))


def test_no_panic_crosses_into_python():
    with pytest.raises(RuntimeError, match="deliberate test panic"):
        _core._test_panic()


def test_methods_listing_is_the_single_source():
    ms = penumbra.methods()
    assert [m["id"] for m in ms] == list(penumbra.METHOD_IDS)
    built = {m["id"] for m in ms if m["built"]}
    assert built == {"pt", "ao", "lt", "bdpt", "pm", "ppm", "sppm", "ic", "vpl", "pbgi", "mlt"}
    pt = next(m for m in ms if m["id"] == "pt")
    names = [p["name"] for p in pt["params"]]
    assert names[:3] == ["max_depth", "rr_depth", "clamp"]
    for p in pt["params"]:
        assert set(p) == {"name", "type", "default", "min", "max", "doc"} and p["doc"]


def test_error_metrics_and_exr_png_round_trip(tmp_path):
    s = lit_floor()
    r = penumbra.render(s, "pt", spp=4, size=(20, 10))
    path = tmp_path / "x.exr"
    penumbra.write_exr(path, r.image, r.aovs)
    back = penumbra.read_exr(path)
    assert back.shape == (10, 20, 4)
    assert np.array_equal(back, r.image)
    m = penumbra.error_metrics(r.image, r.image)
    assert m["rel_mse"] == 0 and m["mse"] == 0 and m["mean_ratio"] == [1.0, 1.0, 1.0]
    m2 = penumbra.error_metrics(r.image * 2, r.image)
    assert m2["mean_ratio"][0] == pytest.approx(2.0, rel=1e-5)
    y = r.image[..., :3].astype(np.float64)
    assert m2["rel_mse"] == pytest.approx(np.mean(y * y / (y * y + 0.01)), rel=1e-4)
    penumbra.write_png(tmp_path / "x.png", r.image)
    from PIL import Image

    png = np.asarray(Image.open(tmp_path / "x.png"))
    assert png.shape == (10, 20, 3)
    # sRGB encoding: linear 0.5 → 188
    penumbra.write_png(tmp_path / "g.png", np.full((2, 2, 4), 0.5, np.float32))
    assert np.asarray(Image.open(tmp_path / "g.png"))[0, 0, 0] in (187, 188)
    with pytest.raises(FileNotFoundError):
        penumbra.read_exr(tmp_path / "missing.exr")
    (tmp_path / "junk.exr").write_bytes(b"not an exr")
    with pytest.raises(ValueError, match="junk.exr"):
        penumbra.read_exr(tmp_path / "junk.exr")


def test_threads_do_not_change_the_image():
    s = lit_floor()
    a = penumbra.render(s, "pt", spp=4, size=(33, 17), threads=1, seed=3).image
    b = penumbra.render(s, "pt", spp=4, size=(33, 17), threads=2, seed=3).image
    assert np.array_equal(a, b)


def test_instances_share_meshes():
    s = penumbra.Scene()
    s.add_material("w", {"base_color": [0.7, 0.7, 0.7]})
    p, i = quad(0.2)
    m = s.add_mesh("tile", p, i)
    for k in range(50):
        t = np.eye(4)
        t[:3, 3] = [k % 10 * 0.5 - 2.25, k // 10 * 0.5 - 1.0, 0.0]
        s.add_instance(m, t, f"tile{k}")
    info = s.info()
    assert info["triangles"] == 2 and info["instanced_triangles"] == 100 and info["instances"] == 50
    s.add_light("sun-ish", {"type": "point", "position": [0, 0, 3], "intensity": [30, 30, 30]})
    cam = np.eye(4)
    cam[2, 3] = 5.0
    s.set_camera({"transform": cam, "fov": 60})
    r = penumbra.render(s, "pt", spp=2, size=(32, 32))
    assert (r.image[..., 0] > 0).mean() > 0.3


def test_every_built_method_reports_an_error_estimate():
    s = lit_floor()
    biased = {"pm", "ppm", "sppm", "ic", "pbgi"}
    cases = [(m["id"], {}) for m in penumbra.methods() if m["built"]] + [("ao", {"cache": True})]
    for method, settings in cases:
        r = penumbra.render(s, method, spp=4, size=(12, 8), seed=2, settings=settings)
        est = r.report["error_estimate"]
        assert {"rel_mse", "kind", "curve"} <= set(est), (method, est)
        assert isinstance(est["rel_mse"], float) and est["rel_mse"] >= 0.0, (method, est)
        kind = "variance only (biased method)" if method in biased or settings else "variance"
        assert est["kind"] == kind, (method, settings, est["kind"])
        curve = est["curve"]
        assert curve and all(len(p) == 3 for p in curve), (method, curve)
        assert curve[-1][1] == r.report["spp"] and curve[-1][2] == est["rel_mse"], (method, curve)
        spp = [p[1] for p in curve]
        assert spp == sorted(set(spp)), (method, spp)

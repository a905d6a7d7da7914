"""Compositor passes: Depth (camera-axis distance, as Cycles), Normal (world space) and Albedo
land in the render result next to Combined; Depth and Normal agree with Cycles' own passes."""

import json

import numpy as np
import pytest

import bpy
import scenes

OpenEXR = pytest.importorskip("OpenEXR")


def render_passes(path, engine, spp):
    sc = scenes.basic_scene(engine=engine, spp=spp, sun=False)
    if engine == "PENUMBRA":
        sc.penumbra.pixel_filter = "BOX"
        sc.render.filter_size = 0.01  # as Cycles' below
    if engine == "CYCLES":
        sc.cycles.samples = spp
        sc.cycles.use_denoising = False
        sc.cycles.pixel_filter_type = "BOX"
        sc.cycles.filter_width = 0.01  # every sample through the pixel centre, as our AOVs mostly are
    vl = sc.view_layers[0]
    vl.use_pass_z = True
    vl.use_pass_normal = True
    if engine == "PENUMBRA":
        sc.penumbra.pass_albedo = True
        sc.penumbra.pass_noise = True
    return render_exr(sc, path)


@pytest.fixture(scope="module")
def passes(addon, tmp_path_factory):
    d = tmp_path_factory.mktemp("passes")
    return render_passes(d / "ours.exr", "PENUMBRA", 16), render_passes(d / "cycles.exr", "CYCLES", 4)


def test_passes_exist(passes):
    ours, _ = passes
    assert {"Combined", "Depth.Z", "Normal.X", "Normal.Y", "Normal.Z", "Albedo"} <= set(ours)
    assert ours["Albedo"].shape == (scenes.H, scenes.W, 3)
    assert 0.0 < ours["Albedo"].max() <= 1.0 and np.isfinite(ours["Albedo"]).all()
    assert ours["Combined"][..., :3].mean() > 0.01


def test_noise_pass_is_the_estimated_variance(passes):
    """Noise: each pixel's variance from the two half buffers (16 spp: a few percent of the
    squared pixel value where the image is lit)."""
    ours, _ = passes
    noise = ours["Noise"]
    assert noise.shape == (scenes.H, scenes.W, 3) and np.isfinite(noise).all() and noise.min() >= 0
    img = ours["Combined"][..., :3]
    rel = float(np.mean(noise / (img ** 2 + 1e-2)))
    assert 1e-5 < rel < 0.5, rel


def test_target_error_stops_the_render(addon, tmp_path):
    sc = scenes.basic_scene(engine="PENUMBRA", spp=4096, sun=False)
    sc.penumbra.target_error = 0.02
    sc.render.filepath = str(tmp_path / "t.png")
    bpy.ops.render.render(write_still=True)
    report = json.loads(sc.penumbra.last_report)
    assert report["error_estimate"]["rel_mse"] <= 0.02 and report["spp"] < 4096, report["error_estimate"]


def test_depth_matches_cycles(passes):
    ours, cyc = passes
    a, b = ours["Depth.Z"], cyc["Depth.Z"]
    hit = (a < 1e9) & (b < 1e9)
    assert hit.mean() > 0.3
    assert np.array_equal(a >= 1e9, b >= 1e9) or np.mean((a >= 1e9) != (b >= 1e9)) < 0.05
    rel = np.abs(a[hit] / b[hit] - 1)
    # measured: median 1e-7, edge pixels (mixed surfaces) differ more
    assert np.median(rel) < 1e-3 and np.mean(rel < 0.01) > 0.9


def test_normal_matches_cycles(passes):
    ours, cyc = passes
    na = np.stack([ours[f"Normal.{c}"] for c in "XYZ"], -1)
    nb = np.stack([cyc[f"Normal.{c}"] for c in "XYZ"], -1)
    hit = (ours["Depth.Z"] < 1e9) & (cyc["Depth.Z"] < 1e9)
    la, lb = np.linalg.norm(na[hit], axis=1), np.linalg.norm(nb[hit], axis=1)
    cos = np.sum(na[hit] * nb[hit], axis=1) / np.maximum(la * lb, 1e-12)
    assert np.median(cos) > 0.999 and np.mean(cos > 0.99) > 0.9


def render_exr(sc, path):
    """Render `sc` to a 32-bit multilayer EXR at `path`: its channels by pass name."""
    im = sc.render.image_settings
    im.media_type = "MULTI_LAYER_IMAGE"
    im.file_format = "OPEN_EXR_MULTILAYER"
    im.color_depth = "32"
    sc.render.filepath = str(path)
    bpy.ops.render.render(write_still=True)
    out = {}
    for part in OpenEXR.File(str(path)).parts:  # Blender writes one part per pass
        for k, c in part.channels.items():
            name = k.split(".", 1)[1] if k.count(".") else k
            out[name] = np.asarray(c.pixels, dtype=np.float64)
    return out


def test_cache_debug_passes(addon, tmp_path):
    """ic's record positions, records used and records computed reach Blender's passes, on
    the scene's Principled materials (the cache holds their diffuse layer's irradiance)."""
    sc = scenes.basic_scene(spp=2, sun=False)
    assert all("Principled BSDF" in m.node_tree.nodes for m in bpy.data.materials if m.node_tree)
    sc.penumbra.method = "ic"
    sc.penumbra.ic.rays = 64
    sc.penumbra.pass_cache_debug = True
    ch = render_exr(sc, tmp_path / "ic.exr")
    for name in ("Cache Records.X", "Cache Used.X", "Cache Computed.X"):
        assert name in ch, sorted(ch)
    assert ch["Cache Records.X"].sum() >= 1  # some record projects into the image
    assert ch["Cache Used.X"].max() >= 1
    assert 0 <= ch["Cache Computed.X"].min() and ch["Cache Computed.X"].max() <= 1


def test_vpl_debug_passes(addon, tmp_path):
    """vpl's clamped radiance, evaluations per sample and VPL positions reach Blender's passes."""
    sc = scenes.basic_scene(spp=2, sun=False)
    sc.penumbra.method = "vpl"
    sc.penumbra.vpl.light_paths = 32
    sc.penumbra.pass_vpl_debug = True
    ch = render_exr(sc, tmp_path / "vpl.exr")
    for name in ("VPL Clamped", "VPL Cut.X", "VPL Positions.X"):
        assert name in ch, sorted(ch)
    assert ch["VPL Cut.X"].max() >= 1  # every VPL of a pass is evaluated (no lightcuts)
    assert ch["VPL Positions.X"].sum() >= 1
    assert ch["VPL Clamped"].min() >= 0


def test_pbgi_method_panel_and_debug_passes(addon, tmp_path):
    """pbgi is in the method menu with its generated settings, renders through Blender, and its
    debug passes (surfels splatted, octree level) reach the multilayer EXR."""
    sc = scenes.basic_scene(spp=1, sun=False)
    sc.penumbra.method = "pbgi"
    assert sc.penumbra.pbgi.max_solid_angle == pytest.approx(0.03)
    sc.penumbra.pbgi.bounces = 1
    sc.penumbra.pass_cache_debug = True
    ch = render_exr(sc, tmp_path / "pbgi.exr")
    # (OpenEXR's Python API groups a pass's R, G, B into one channel)
    points = ch.get("PBGI Points", ch.get("PBGI Points.R"))
    assert points is not None and "PBGI Level.X" in ch, sorted(ch)
    assert points.max() > 0
    assert ch["PBGI Level.X"].max() >= 1


def test_shadow_catcher_pass(addon, tmp_path):
    """View Layer > Passes > Shadow Catcher (Cycles' toggle): on the catcher floor of the
    visibility scene it is the ratio whose mean darkens the world in Combined (opaque film:
    Combined = sky x mean(pass) where only the floor is seen); 1 where there is no catcher."""
    import visibility_scenes as vs

    sc = vs.build("floor_catcher", spp=64)
    sc.view_layers[0].cycles.use_pass_shadow_catcher = True
    out = render_exr(sc, tmp_path / "sc.exr")
    s, comb = out["Shadow Catcher"], out["Combined"][..., :3]
    assert s.shape == comb.shape and np.isfinite(s).all()
    assert s.min() < 0.7 and s.max() < 2  # the shadow; above 1 where the cube lights the floor
    floor = (s < 0.999)  # pixels where the catcher was seen (and shadowed)
    np.testing.assert_allclose(comb[floor].mean(-1), 0.2 * s[floor].mean(-1).clip(0, 1), rtol=0.02, atol=2e-3)

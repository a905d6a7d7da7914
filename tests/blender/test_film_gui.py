"""Film options a Cycles user expects (exposure, animated seed, the statistics line) and the
GUI-safety rules of the USD transfer (``bpy.ops`` only on the main thread, Esc while waiting
for it)."""

import json
import threading

import numpy as np
import pytest

import scenes
import visibility_scenes as vs


def _render(tmp_path, name, spp=8):
    return scenes.render_exr(tmp_path / f"{name}.exr")


@pytest.fixture
def scene(addon):
    s = vs.build("base", spp=32)
    s.penumbra.seed = 5
    return s


def test_exposure_scales_colour_not_alpha(scene, tmp_path):
    a = _render(tmp_path, "e1")
    scene.penumbra.film_exposure = 2.0
    b = _render(tmp_path, "e2")
    np.testing.assert_allclose(b[..., :3], 2.0 * a[..., :3], rtol=1e-5, atol=1e-7)
    np.testing.assert_array_equal(a[..., 3], b[..., 3])


def test_animated_seed_changes_the_noise_per_frame(scene, tmp_path):
    scene.frame_set(1)
    a = _render(tmp_path, "f1")
    scene.frame_set(2)
    b = _render(tmp_path, "f2")
    np.testing.assert_array_equal(a, b)  # a static scene, one seed: the same image
    scene.penumbra.use_animated_seed = True
    c = _render(tmp_path, "f2s")
    assert np.abs(c - b).max() > 0
    assert abs(c[..., :3].mean() / b[..., :3].mean() - 1) < 0.05


def test_statistics_line(scene, tmp_path):
    from blender_addon.engine import stats_line

    _render(tmp_path, "s")
    report = json.loads(scene.penumbra.last_report)
    line = stats_line(report, "pt | frame 1")
    assert line.startswith("pt | frame 1 | 32 spp | ")
    assert "est. rel. MSE" in line
    assert stats_line({"spp": 3, "cancelled": True}, "pt").endswith("| cancelled")


def test_on_main_thread_runs_here_or_waits(addon):
    from blender_addon.export_usd import Cancelled, on_main_thread

    assert on_main_thread(lambda: 7) == 7
    with pytest.raises(ZeroDivisionError):
        on_main_thread(lambda: 1 / 0)
    out = {}

    def worker():
        try:
            on_main_thread(lambda: out.setdefault("ran", True), cancelled=lambda: True, poll=0.01)
        except Cancelled:
            out["cancelled"] = True

    t = threading.Thread(target=worker)
    t.start()
    t.join(5)
    assert out.get("cancelled") and not t.is_alive()


def test_usd_export_runs_on_the_main_thread(scene, tmp_path, monkeypatch):
    from blender_addon import export_usd

    seen = []
    real = export_usd.export_usd

    def spy(path):
        seen.append(threading.current_thread() is threading.main_thread())
        return real(path)

    monkeypatch.setattr(export_usd, "export_usd", spy)
    scene.penumbra.transfer = "USD"
    img = _render(tmp_path, "usd")
    assert seen == [True]
    assert np.isfinite(img).all() and img[..., :3].mean() > 0.05


def test_engine_errors_reach_the_report_and_the_result_closes(scene, tmp_path, monkeypatch):
    """An error inside the engine (here a stand-in for a bad scene) is reported with the
    engine's own words, and the render result is still committed and closed (an open result
    crashes bpy 5.0.1): Blender keeps running and renders again."""
    from blender_addon import engine

    def boom(*a, **k):
        raise ValueError('light "lamp": the engine refused it')

    monkeypatch.setattr(engine.penumbra, "render", boom)
    with pytest.raises(RuntimeError, match='Penumbra: light "lamp": the engine refused it'):
        _render(tmp_path, "err")  # headless, Blender raises the ERROR report from the operator
    # Blender is still alive and renders again
    monkeypatch.undo()
    assert np.isfinite(_render(tmp_path, "after")).all()

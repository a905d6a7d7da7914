"""Esc at every phase of an F12 render (issue #20, "cancel anywhere"): during the export (both
scene transfers), the BVH build, a photon pass, the irradiance-cache fill and the pixel passes.
``engine.test_break`` stands in for the user's Esc; it answers True once the render reached the
phase under test (the phase comes from the engine's progress events). Each time the render
returns without an error, keeps what it had (tiles rendered before the Esc), reports the cancel,
and Blender renders normally afterwards (it did not crash and the engine is usable)."""

import json
import time

import bpy
import pytest

import scenes


def report():
    raw = bpy.context.scene.penumbra.last_report
    return json.loads(raw) if raw else None


class Esc:
    """``test_break`` that presses Esc once ``when(phase, info)`` holds for a progress event
    (``phase`` None: before any event, e.g. during the export)."""

    def __init__(self, monkeypatch, when):
        from blender_addon import engine
        from blender_addon.deps import penumbra

        self.when, self.phase, self.info, self.phases, self.polls = when, None, {}, [], 0
        monkeypatch.setattr(engine, "test_break", self.test_break)
        real = penumbra.render

        def render(scene, method, on_progress=None, **kw):
            def progress(fraction, info):
                self.info = info if isinstance(info, dict) else {}
                self.phase = self.info.get("phase")
                if self.phase and (not self.phases or self.phases[-1] != self.phase):
                    self.phases.append(self.phase)
                return on_progress(fraction, info) if on_progress else True

            return real(scene, method, on_progress=progress, **kw)

        monkeypatch.setattr(penumbra, "render", render)

    def test_break(self, _engine):
        self.polls += 1
        return bool(self.when(self.phase, self.info))


def render_after_esc(tmp_path, name):
    bpy.context.scene.penumbra.last_report = ""
    t = time.perf_counter()
    img = scenes.render_png(tmp_path / f"{name}.png")
    return img, time.perf_counter() - t


def still_renders(tmp_path, monkeypatch):
    """Blender and the engine are fine after the Esc: a normal render gives an image."""
    monkeypatch.undo()
    s = scenes.basic_scene(spp=4)
    s.penumbra.method = "pt"
    img = scenes.render_png(tmp_path / "after.png")
    assert img[..., :3].mean() > 0.01
    assert report()["cancelled"] is False


@pytest.mark.parametrize("transfer", ["BPY", "USD"])
def test_esc_during_export(addon, tmp_path, monkeypatch, transfer):
    s = scenes.basic_scene(spp=64)
    s.penumbra.transfer = transfer
    esc = Esc(monkeypatch, lambda phase, info: True)  # at the first poll: inside the export
    img, dt = render_after_esc(tmp_path, f"export-{transfer}")
    print(f"{transfer}: Esc during the export, returned after {dt:.2f} s, {esc.polls} polls")
    assert esc.polls >= 1
    assert esc.phases == []  # the engine never started
    assert report() is None  # no render report: nothing was rendered
    assert img.shape[:2] == (scenes.H, scenes.W)
    still_renders(tmp_path, monkeypatch)


def test_esc_during_the_bvh_build(addon, tmp_path, monkeypatch):
    s = scenes.basic_scene(spp=64)
    # 2 × 500² triangles: a BVH build of a few tenths of a second, so progress events arrive
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=501, y_subdivisions=501, size=5, location=(0, 0, 0.01))
    esc = Esc(monkeypatch, lambda phase, info: phase == "bvh")
    img, dt = render_after_esc(tmp_path, "bvh")
    r = report()
    print(f"Esc during the BVH build: returned after {dt:.2f} s, phases {esc.phases}")
    assert esc.phases == ["bvh"]
    assert r["cancelled"] is True and r["spp"] == 0
    assert img.shape[:2] == (scenes.H, scenes.W)
    still_renders(tmp_path, monkeypatch)


@pytest.mark.parametrize("method,setting,value,phase", [
    ("sppm", "photons_per_pass", 3_000_000, "photon pass (`photons_per_pass`)"),
    ("ic", "rays", 4000, "ic: filling the cache"),
])
def test_esc_during_a_long_phase(addon, tmp_path, monkeypatch, method, setting, value, phase):
    s = scenes.basic_scene(spp=16)
    s.penumbra.method = method
    setattr(getattr(s.penumbra, method), setting, value)
    esc = Esc(monkeypatch, lambda p, info: p == phase)
    img, dt = render_after_esc(tmp_path, method)
    r = report()
    print(f"{method}: Esc during '{phase}', returned after {dt:.2f} s, spp {r['spp']}, phases {esc.phases}")
    assert phase in esc.phases
    assert r["cancelled"] is True
    assert dt < 20
    assert img.shape[:2] == (scenes.H, scenes.W)
    if r["spp"] > 0:  # sppm's eye pass was merged before its photon pass: it is kept
        assert img[..., :3].mean() > 0.01
    still_renders(tmp_path, monkeypatch)


def test_esc_during_the_pixel_passes_keeps_them(addon, tmp_path, monkeypatch):
    s = scenes.basic_scene(spp=4000)
    s.render.resolution_x, s.render.resolution_y = 64, 48
    esc = Esc(monkeypatch, lambda phase, info: (info.get("spp") or 0) >= 2)
    img, dt = render_after_esc(tmp_path, "pixels")
    r = report()
    print(f"pt: Esc after 2 passes, returned after {dt:.2f} s, spp {r['spp']}")
    assert r["cancelled"] is True and 2 <= r["spp"] < 4000
    assert img[..., :3].mean() > 0.01  # the passes done are kept
    still_renders(tmp_path, monkeypatch)

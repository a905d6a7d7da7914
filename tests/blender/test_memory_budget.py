"""Inside Blender the engine's memory budget is what Blender leaves: a panel value of 0 becomes
75 % of the system's available memory at render time (Linux), a value set by the user is kept,
and a budget too small for the render fails with the engine's words in the report."""

import json
import sys

import pytest

import scenes
from blender_addon import memory


def report():
    import bpy

    return json.loads(bpy.context.scene.penumbra.last_report)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="MemAvailable is read from /proc")
def test_zero_means_what_blender_leaves(addon, tmp_path):
    scenes.basic_scene()
    avail = memory.available_bytes()
    scenes.render_png(tmp_path / "a.png")
    got = report()["settings"]["max_memory"]
    # available memory moves a little between the two readings
    assert 0.6 * avail < got < 0.9 * avail, (got, avail)


def test_a_set_budget_is_kept(addon, tmp_path):
    s = scenes.basic_scene()
    s.penumbra.pt.max_memory = 8_000_000_000
    scenes.render_png(tmp_path / "b.png")
    assert report()["settings"]["max_memory"] == 8_000_000_000


def test_with_budget_leaves_other_settings_alone():
    assert memory.with_budget({"max_memory": 5, "spp": 3}) == {"max_memory": 5, "spp": 3}
    out = memory.with_budget({"max_memory": 0, "spp": 3})
    assert out["spp"] == 3 and (out["max_memory"] > 0 or memory.available_bytes() is None)

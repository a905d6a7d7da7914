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


# macOS and Windows paths, with the platform's functions stood in for (these run anywhere)

VM_STAT = """Mach Virtual Memory Statistics: (page size of 16384 bytes)
Pages free:                               10000.
Pages active:                            200000.
Pages inactive:                           30000.
Pages speculative:                         5000.
Pages throttled:                              0.
Pages wired down:                         90000.
"""


def test_macos_counts_free_inactive_and_speculative_pages(monkeypatch):
    monkeypatch.setattr(sys, "platform", "darwin")
    monkeypatch.setattr(memory, "_vm_stat", lambda: VM_STAT)
    assert memory.available_bytes() == (10000 + 30000 + 5000) * 16384
    out = memory.with_budget({"max_memory": 0})
    assert out["max_memory"] == int(0.75 * 45000 * 16384)


def test_macos_without_vm_stat_asks_sysctl(monkeypatch):
    def fail():
        raise OSError("no vm_stat")

    monkeypatch.setattr(sys, "platform", "darwin")
    monkeypatch.setattr(memory, "_vm_stat", fail)
    values = {"vm.page_free_count": 2000, "hw.pagesize": 4096}
    monkeypatch.setattr(memory, "_sysctl", values.get)
    assert memory.available_bytes() == 2000 * 4096
    monkeypatch.setattr(memory, "_sysctl", lambda name: None)
    assert memory.available_bytes() is None
    assert memory.with_budget({"max_memory": 0}) == {"max_memory": 0}  # the engine's default


class _Kernel32:
    def __init__(self, avail, ok=True):
        self.avail, self.ok, self.length = avail, ok, None

    def GlobalMemoryStatusEx(self, ref):  # noqa: N802 - the Win32 name
        stat = ref._obj  # the structure ctypes.byref points at
        self.length = stat.dwLength
        stat.ullTotalPhys = 4 * self.avail
        stat.ullAvailPhys = self.avail
        return 1 if self.ok else 0


def test_windows_reads_global_memory_status_ex(monkeypatch):
    k = _Kernel32(6 * 2**30)
    monkeypatch.setattr(sys, "platform", "win32")
    monkeypatch.setattr(memory, "_kernel32", lambda: k)
    assert memory.available_bytes() == 6 * 2**30
    assert k.length == 64  # dwLength = sizeof(MEMORYSTATUSEX)
    assert memory.with_budget({"max_memory": 0, "spp": 2}) == {"max_memory": int(0.75 * 6 * 2**30), "spp": 2}
    monkeypatch.setattr(memory, "_kernel32", lambda: _Kernel32(1, ok=False))
    assert memory.available_bytes() is None


def test_an_unknown_platform_keeps_the_engine_default(monkeypatch):
    monkeypatch.setattr(sys, "platform", "sunos5")
    assert memory.available_bytes() is None
    assert memory.with_budget({"max_memory": 0}) == {"max_memory": 0}


def test_sysctl_reads_a_value_or_gives_none():
    # on Linux libc has no sysctlbyname: None, never an exception
    v = memory._sysctl("hw.pagesize")
    assert v is None or v > 0

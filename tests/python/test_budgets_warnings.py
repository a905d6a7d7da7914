"""Issue #20: warnings that say why (report, CLI stderr), the memory budget as an error
naming `max_memory`, a Python signal (SIGALRM, Ctrl-C) cancelling a render inside a long
photon phase, and the CLI's first Ctrl-C writing the partial image."""

import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import penumbra

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CORNELL = os.path.join(ROOT, "scenes", "cornell-box.usda")
HUGE = 10**15  # max_memory: no memory limit, so the deadline or the signal must stop it


def floor(light=True, camera=True, normals=None, uvs=None, positions=None, material=None):
    s = penumbra.Scene()
    s.add_material("floor", material or {"type": "diffuse", "base_color": [0.5, 0.5, 0.5]})
    p = positions if positions is not None else np.array(
        [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float32)
    i = np.array([[0, 1, 2], [0, 2, 3]], np.uint32)
    m = s.add_mesh("floor", p, i, normals=normals, uvs=uvs)
    s.add_instance(m, np.eye(4), "floor")
    if light:
        s.add_light("key", {"type": "point", "position": [0.2, 0.1, 1.0], "intensity": [2, 2, 2]})
    if camera:
        cam = np.eye(4)
        cam[2, 3] = 2.0
        s.set_camera({"transform": cam, "fov": 50})
    return s


def warnings_of(scene, method="pt"):
    r = penumbra.render(scene, method, spp=1, size=(8, 8))
    w = r.report["warnings"]
    assert isinstance(w, list) and all(isinstance(x, str) for x in w)
    return w


def one(ws, *words):
    hit = [w for w in ws if all(x in w for x in words)]
    assert hit, f"no warning with {words} in {ws}"
    return hit[0]


def test_a_clean_scene_has_no_warnings():
    assert warnings_of(floor()) == []


def test_warnings_say_why():
    one(warnings_of(floor(light=False)), "no lights", "black")
    one(warnings_of(floor(camera=False)), "no camera", "default pinhole")
    # one of the two triangles has zero area (a repeated vertex)
    p = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [1, 1, 0]], np.float32)
    one(warnings_of(floor(positions=p)), 'mesh "floor"', "1 of 2 triangles", "degenerate")
    n = np.tile([0, 0, 1.0], (4, 1)).astype(np.float32)
    n[1] = np.nan
    one(warnings_of(floor(normals=n)), 'mesh "floor"', "1 normals", "NaN/Inf")
    uv = np.zeros((4, 2), np.float32)
    uv[2, 0] = np.inf
    one(warnings_of(floor(uvs=uv)), 'mesh "floor"', "1 UVs", "NaN/Inf")
    s = floor()
    s.add_light("dark", {"type": "point", "position": [0, 0, 1], "intensity": [0, 0, 0]})
    one(warnings_of(s), 'light "dark"', "zero power")
    s = floor()
    s.add_light("flat", {"type": "rect", "transform": np.eye(4), "width": 0.0, "height": 1.0,
                         "radiance": [1, 1, 1]})
    one(warnings_of(s), 'light "flat"', "zero area")
    s = floor()
    s.add_light("blinding", {"type": "point", "position": [0, 0, 1], "intensity": [1e36, 1e36, 1e36]})
    one(warnings_of(s), 'light "blinding"', "f32 overflows")
    s = floor(material={"type": "diffuse", "base_color": [0.5] * 3, "emission": [1e35] * 3})
    one(warnings_of(s), 'material "floor"', "emission", "f32 overflows")


def test_non_finite_texels_are_repaired_and_named():
    s = floor()
    tex = np.ones((2, 2, 3), np.float32)
    tex[0, 0, 1] = np.nan
    tex[1, 1, 0] = -np.inf
    s.add_texture("checker", tex)
    r = penumbra.render(s, "pt", spp=2, size=(8, 8))
    one(r.report["warnings"], 'texture "checker"', "2 texel values", "set to 0")
    assert np.isfinite(r.image).all()


def test_over_the_memory_budget_is_a_value_error_naming_max_memory():
    s = penumbra.load_usd(CORNELL)[0]
    # the budget counts what the engine holds already (other tests' scenes in a full run):
    # read that from the error of a budget too small for anything, then leave room for the
    # film and the BVH but not for 200k photon paths (~80 MB)
    with pytest.raises(ValueError, match=r"beside the [0-9.]+ (B|kB|MB|GB) the engine holds") as e:
        penumbra.render(s, "pm", spp=1, size=(8, 8), settings={"max_memory": 1})
    num, unit = re.search(r"beside the ([0-9.]+) (kB|MB|GB|B) the engine", str(e.value)).groups()
    held = float(num) * {"B": 1, "kB": 1e3, "MB": 1e6, "GB": 1e9}[unit]
    budget = int(held + 5_000_000)
    with pytest.raises(ValueError, match=r"global photon map.*max_memory = "):
        penumbra.render(s, "pm", spp=1, size=(8, 8),
                        settings={"photons": 200000, "max_memory": budget})
    # the repro: a billion photons at the default budget is an error, not an abort
    with pytest.raises(ValueError, match=r"max_memory.*physical memory"):
        penumbra.render(s, "pm", spp=1, size=(8, 8), settings={"photons": 1_000_000_000})


class Alarm(Exception):
    pass


def test_sigalrm_cancels_a_render_inside_the_photon_phase():
    s = penumbra.load_usd(CORNELL)[0]

    def on_alarm(signum, frame):
        raise Alarm()

    old = signal.signal(signal.SIGALRM, on_alarm)
    t0 = time.perf_counter()
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.5)
        with pytest.raises(Alarm):
            penumbra.render(s, "pm", spp=1, size=(8, 8),
                            settings={"photons": 1_000_000_000, "max_memory": HUGE})
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    # ticks every 50 ms; the phase stops within a chunk (2 loaded cores: allow 3 s)
    assert time.perf_counter() - t0 < 3.5


def grid(n):
    """``floor`` with a 2·n² triangle grid: a BVH build of seconds at n = 750 (1.1M triangles)."""
    s = floor()
    u = np.linspace(-1, 1, n + 1, dtype=np.float32)
    x, y = np.meshgrid(u, u)
    p = np.stack([x, y, 0.02 * np.sin(20 * x) * np.cos(20 * y) + 0.1], -1).reshape(-1, 3)
    a = (np.arange(n)[None, :] + (n + 1) * np.arange(n)[:, None]).reshape(-1).astype(np.uint32)
    i = np.concatenate([np.stack([a, a + 1, a + n + 2], 1), np.stack([a, a + n + 2, a + n + 1], 1)])
    s.add_instance(s.add_mesh("grid", p.astype(np.float32), i), np.eye(4), "grid")
    return s


def test_sigalrm_during_the_bvh_build_raises():
    # the build sends progress events ({"phase": "bvh"}) every 50 ms, so the signal handler
    # runs; the build stops after its current uninterruptible obvhs call
    s = grid(750)
    phases = []

    def on_alarm(signum, frame):
        raise Alarm()

    old = signal.signal(signal.SIGALRM, on_alarm)
    t0 = time.perf_counter()
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.3)
        with pytest.raises(Alarm):
            penumbra.render(s, "pt", spp=1, size=(8, 8), settings={"max_memory": HUGE},
                            on_progress=lambda f, info: phases.append(info.get("phase")) or True)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    dt = time.perf_counter() - t0
    print(f"SIGALRM during the BVH build raised after {dt:.2f} s, phases {set(phases)}")
    assert phases and set(phases) == {"bvh"}
    assert dt < 15  # one obvhs call (about 3 s here) at most


def test_a_bvh_that_would_overrun_the_budget_is_refused_naming_the_mesh():
    t0 = time.perf_counter()
    # refused up front by the probe (naming the mesh), or — when the probe lets it start, as on
    # an idle machine — stopped between the build's pieces
    with pytest.raises(ValueError, match=r"BVH of .*mesh 'grid'.*`time` = 0.2 s"
                                         r"|`time` = 0.2 s\) ran out while building the BVH"):
        penumbra.render(grid(750), "pt", time=0.2, size=(8, 8), settings={"max_memory": HUGE})
    assert time.perf_counter() - t0 < 0.2 + 1.0 + 1.5


def cli(*args):
    exe = os.path.join(os.path.dirname(sys.executable), "penumbra")
    return [exe, *args]


def test_cli_prints_the_warnings_on_stderr(tmp_path):
    usda = tmp_path / "dark.usda"
    usda.write_text("""#usda 1.0
(
    metersPerUnit = 1
    upAxis = "Z"
)
def Mesh "floor"
{
    int[] faceVertexCounts = [4]
    int[] faceVertexIndices = [0, 1, 2, 3]
    point3f[] points = [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)]
}
""")
    p = subprocess.run(cli("render", str(usda), "--spp", "1", "--size", "8x8", "-o",
                           str(tmp_path / "dark.exr")), capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert "warning:" in p.stderr and "no lights" in p.stderr and "black" in p.stderr, p.stderr
    assert "no camera" in p.stderr, p.stderr


def test_cli_ctrl_c_cancels_and_writes_the_partial_image(tmp_path):
    out = tmp_path / "partial.exr"
    rep = tmp_path / "partial.json"
    p = subprocess.Popen(cli("render", CORNELL, "-m", "pt", "--spp", "1000000", "--size", "16x16",
                             "-o", str(out), "--report", str(rep)),
                         stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    time.sleep(4.0)  # interpreter start, USD load, a few passes
    p.send_signal(signal.SIGINT)
    try:
        _, err = p.communicate(timeout=30)
    finally:
        p.kill()
    assert p.returncode == 130, err
    assert out.exists(), err
    import json
    r = json.loads(rep.read_text())
    assert r["cancelled"] and r["spp"] >= 1, r
    img = penumbra.read_exr(str(out))
    assert np.isfinite(img).all() and img[..., :3].mean() > 0

"""The generated test scenes (scenes/generate.py): what each contains, where, and how bright its light is."""

import importlib.util
import math

import numpy as np
import pytest

pytest.importorskip("pxr")
from penumbra.usd import read_usd  # noqa: E402

NEW = ["light-box", "pool", "pool-sphere", "glass-sphere", "glass-sphere-small-light", "bathroom"]
# sunlit-room: tests/python/test_ic.py; materials: tests/python/test_materials_usd_cycles.py;
# the Principled variants: tests/python/test_principled_caching.py
ALL = ["cornell-box", "furnace"] + NEW + ["sunlit-room", "materials", "cornell-box-principled",
                                          "sunlit-room-principled", "door-ajar", "lamp-fixture"]
TRIANGLES = {
    "light-box": {"room": 12, "lamp": 2},
    "pool": {"basin": 2 * (16 * 16 + 4 * 16 * 6), "water": 2 * 128 * 128},
    "glass-sphere": {"floor": 2, "sphere": 96 * 2 + 96 * 46 * 2},
    "bathroom": {"floor": 2, "walls": 10, "cabinet": 10, "mirror": 2, "cord": 10,
                 "shell_outer": 64 * 2 + 64 * 30 * 2, "shell_inner": 64 * 2 + 64 * 30 * 2},
}
TRIANGLES["pool-sphere"] = TRIANGLES["pool"]
TRIANGLES["glass-sphere-small-light"] = TRIANGLES["glass-sphere"]


@pytest.fixture(scope="module")
def gen(scenes_dir):
    spec = importlib.util.spec_from_file_location("generate", scenes_dir / "generate.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def scenes(scenes_dir):
    return {name: read_usd(scenes_dir / f"{name}.usda") for name in ALL}


def world(data, suffix):
    """World positions [V, 3], triangles [T, 3, 3] and the mesh of the mesh named ``.../suffix``."""
    (k,) = [k for k, m in enumerate(data.meshes) if m.name.rsplit("/", 1)[1] == suffix]
    m, inst = data.meshes[k], next(x for x in data.instances if x.mesh == k)
    p = (inst.transform @ np.c_[m.positions, np.ones(len(m.positions))].T).T[:, :3]
    return p, p[m.indices], m


def normals_of(tris):
    n = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def areas_of(tris):
    return 0.5 * np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), axis=1)


def materials_of(data, mesh):
    return [data.materials[i][1] for i in mesh.material_ids]


def light_power(data) -> float:
    """Total emitted power in watts (grey lights): lights plus emissive triangles."""
    total = 0.0
    for _, light in data.lights:
        if light["type"] == "point":
            total += 4 * math.pi * light["intensity"][0]
        elif light["type"] == "sphere":
            total += math.pi * light["radiance"][0] * 4 * math.pi * light["radius"] ** 2
        else:
            raise AssertionError(light["type"])
    for m in data.meshes:
        _, tris, _ = world(data, m.name.rsplit("/", 1)[1])
        for area, mat in zip(areas_of(tris), materials_of(data, m)):
            if "emission" in mat:
                sides = 2 if mat.get("emission_two_sided") else 1
                total += sides * math.pi * mat["emission"][0] * area
    return total


def camera_ray(data):
    m = np.asarray(data.camera["transform"])
    return m[:3, 3], -m[:3, 2]


# -- every scene ------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ALL)
def test_loads_without_warnings(scenes, name):
    d = scenes[name]
    assert d.warnings == []
    assert d.camera is not None and d.resolution == ((64, 64) if name in ("furnace", "materials") else (256, 256))


@pytest.mark.parametrize("name", NEW)
def test_triangle_counts(scenes, name):
    d = scenes[name]
    got = {m.name.rsplit("/", 1)[1]: len(m.indices) for m in d.meshes}
    assert got == TRIANGLES[name]
    assert sum(got.values()) <= 50_000
    assert len(d.instances) == len(d.meshes)


@pytest.mark.parametrize("name", NEW)
def test_light_power_matches_the_documented_one(scenes, scenes_dir, name):
    from pxr import Sdf

    documented = Sdf.Layer.FindOrOpen(str(scenes_dir / f"{name}.usda")).customLayerData
    assert light_power(scenes[name]) == pytest.approx(documented["penumbra:light_power"], rel=1e-5)


def test_generated_scenes_are_up_to_date(gen, scenes_dir, tmp_path):
    assert sorted(gen.SCENES) == sorted(f"{n}.usda" for n in ALL)
    for name, write in gen.SCENES.items():  # in order: a sublayering variant after its base
        write(tmp_path / name)
        assert (tmp_path / name).read_text() == (scenes_dir / name).read_text(), f"run `make scenes` ({name})"


def test_generation_is_deterministic(gen, tmp_path):
    for run in ("a", "b"):
        (tmp_path / run).mkdir()
        gen.write_pool(tmp_path / run / "pool.usda")
    assert (tmp_path / "a" / "pool.usda").read_bytes() == (tmp_path / "b" / "pool.usda").read_bytes()


# -- light-box --------------------------------------------------------------------------------


def test_light_box(scenes):
    d = scenes["light-box"]
    room, room_tris, room_mesh = world(d, "room")
    np.testing.assert_allclose(room.min(0), [-2.5, -2.0, 0.0])
    np.testing.assert_allclose(room.max(0), [2.5, 2.0, 3.0])
    centre = np.array([0.0, 0.0, 1.5])
    assert (np.einsum("ij,ij->i", normals_of(room_tris), centre - room_tris.mean(1)) > 0).all()  # inward
    lamp, lamp_tris, lamp_mesh = world(d, "lamp")
    np.testing.assert_allclose(lamp[:, 2], 2.7)  # 30 cm under the ceiling
    np.testing.assert_allclose(np.ptp(lamp[:, :2], axis=0), [0.5, 0.5])
    np.testing.assert_allclose(normals_of(lamp_tris), [[0, 0, 1]] * 2, atol=1e-7)  # emits upward
    (mat,) = {str(m): m for m in materials_of(d, lamp_mesh)}.values()
    assert mat == {"type": "diffuse", "base_color": [0.0, 0.0, 0.0], "emission": [100.0] * 3}  # one-sided, black back
    assert d.lights == []  # the lamp is the only light
    assert light_power(d) == pytest.approx(math.pi * 100 * 0.25)
    eye, _ = camera_ray(d)
    assert (eye > room.min(0)).all() and (eye < room.max(0)).all()  # inside the room


# -- pool -------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["pool", "pool-sphere"])
def test_pool_basin(scenes, name):
    d = scenes[name]
    basin, tris, mesh = world(d, "basin")
    np.testing.assert_allclose(basin.min(0), [-2.0, -2.0, -1.5])
    np.testing.assert_allclose(basin.max(0), [2.0, 2.0, 0.0])
    inward = np.einsum("ij,ij->i", normals_of(tris), np.array([0, 0, -0.75]) - tris.mean(1))
    assert (inward > 0).all()
    colours = np.array([m["base_color"][0] for m in materials_of(d, mesh)])
    assert set(colours.tolist()) == {0.8, 0.5}
    assert (colours == 0.8).sum() == (colours == 0.5).sum()
    # Checker: neighbouring floor tiles differ (2 triangles per 0.25 m tile).
    floor = np.isclose(tris[:, :, 2], -1.5).all(1)
    c = tris[floor].mean(1)
    ij = np.floor((c[:, :2] + 2.0) / 0.25).astype(int)
    for (i, j), col in zip(ij, colours[floor]):
        assert col == (0.8 if (i + j) % 2 == 0 else 0.5)


@pytest.mark.parametrize("name", ["pool", "pool-sphere"])
def test_pool_water(scenes, gen, name):
    d = scenes[name]
    p, tris, mesh = world(d, "water")
    np.testing.assert_allclose(p[:, :2].min(0), [-2, -2])
    np.testing.assert_allclose(p[:, :2].max(0), [2, 2])
    h = p[:, 2] + 0.2
    assert np.abs(h).max() <= 0.02 + 1e-6 and np.abs(h).max() > 0.019  # peak amplitude 2 cm
    assert abs(h.mean()) < 2e-3
    # Wavelength 0.5 m: the height follows the generator's two waves of k = 2 pi / 0.5.
    expected, _, _ = gen.pool_height(p[:, 0], p[:, 1])
    np.testing.assert_allclose(h, expected, atol=2e-5)
    assert (normals_of(tris)[:, 2] > 0.9).all()  # faces up: air above, water below
    assert mesh.normals is not None and (mesh.normals[:, 2] > 0.9).all()
    (mat,) = {str(m): m for m in materials_of(d, mesh)}.values()
    assert mat == {"type": "dielectric", "ior": 1.33, "roughness": 0.0, "thin_walled": False,
                   "transmission_color": [1.0, 1.0, 1.0]}


def test_pool_lights(scenes):
    (_, point), = scenes["pool"].lights
    (_, sphere), = scenes["pool-sphere"].lights
    assert point["type"] == "point" and sphere["type"] == "sphere"
    assert point["position"] == sphere["position"]
    x, y, z = point["position"]
    assert z == pytest.approx(-0.2 + 2.5) and math.hypot(x, y) > 0.5  # 2.5 m above the water, off-centre
    assert point["intensity"][0] == pytest.approx(200 / (4 * math.pi), rel=1e-6)
    assert sphere["radius"] == pytest.approx(0.05)
    for d in (scenes["pool"], scenes["pool-sphere"]):
        assert light_power(d) == pytest.approx(200.0, rel=1e-6)


def test_pool_camera_looks_at_the_floor_through_the_water(scenes):
    d = scenes["pool"]
    eye, fwd = camera_ray(d)
    assert eye[2] > 0.0 and fwd[2] < -0.8
    hit = eye + fwd * (-1.5 - eye[2]) / fwd[2]  # the central ray on the floor plane
    assert (np.abs(hit[:2]) < 1.5).all()
    # Every corner ray crosses the water plane inside the basin.
    m = np.asarray(d.camera["transform"])
    t = math.tan(math.radians(d.camera["fov"]) / 2)
    for sx in (-1, 1):
        for sy in (-1, 1):
            ray = m[:3, :3] @ np.array([sx * t, sy * t, -1.0])
            at = eye + ray * (-0.2 - eye[2]) / ray[2]
            assert (np.abs(at[:2]) < 1.9).all()


# -- glass sphere -----------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["glass-sphere", "glass-sphere-small-light"])
def test_glass_sphere(scenes, name):
    d = scenes[name]
    p, tris, mesh = world(d, "sphere")
    centre = np.array([0.0, 0.0, 0.5])
    np.testing.assert_allclose(np.linalg.norm(p - centre, axis=1), 0.5, atol=1e-6)
    assert p[:, 2].min() == pytest.approx(0.0, abs=1e-6)  # resting on the floor
    assert (np.einsum("ij,ij->i", normals_of(tris), tris.mean(1) - centre) > 0).all()  # outward
    np.testing.assert_allclose(mesh.normals, (p - centre) / 0.5, atol=1e-5)  # smooth normals
    (mat,) = {str(m): m for m in materials_of(d, mesh)}.values()
    assert mat["type"] == "dielectric" and mat["ior"] == 1.5 and mat["roughness"] == 0.0
    floor, floor_tris, floor_mesh = world(d, "floor")
    np.testing.assert_allclose(floor[:, 2], 0.0)
    np.testing.assert_allclose(normals_of(floor_tris), [[0, 0, 1]] * 2, atol=1e-7)
    assert materials_of(d, floor_mesh)[0] == {"type": "diffuse", "base_color": [0.8, 0.8, 0.8]}
    (_, light), = d.lights
    assert light["type"] == ("point" if name == "glass-sphere" else "sphere")
    assert light_power(d) == pytest.approx(200.0, rel=1e-6)
    eye, fwd = camera_ray(d)
    to_sphere = (centre - eye) / np.linalg.norm(centre - eye)
    assert np.dot(fwd, to_sphere) > math.cos(math.radians(10))  # the sphere is near the image centre


# -- bathroom ---------------------------------------------------------------------------------


def test_bathroom(scenes):
    d = scenes["bathroom"]
    everything = np.vstack([world(d, m.name.rsplit("/", 1)[1])[0] for m in d.meshes])
    np.testing.assert_allclose(everything.min(0), [-1.5, -1.5, 0.0])
    np.testing.assert_allclose(everything.max(0), [1.5, 1.5, 2.5])
    for part in ("walls", "floor"):
        _, tris, mesh = world(d, part)
        assert all(m["type"] == "diffuse" for m in materials_of(d, mesh))
        assert (np.einsum("ij,ij->i", normals_of(tris), np.array([0, 0, 1.25]) - tris.mean(1)) > 0).all()
    mirror, mtris, mmesh = world(d, "mirror")
    assert materials_of(d, mmesh)[0] == {"type": "conductor", "base_color": [0.95] * 3, "roughness": 0.0}
    np.testing.assert_allclose(mirror[:, 1], 1.49)  # 1 cm in front of the +y wall
    np.testing.assert_allclose(normals_of(mtris), [[0, -1, 0]] * 2, atol=1e-7)  # faces into the room
    centre = np.array([0.0, 0.0, 2.0])
    for part, radius, sign in (("shell_outer", 0.1, 1), ("shell_inner", 0.095, -1)):
        p, tris, mesh = world(d, part)
        np.testing.assert_allclose(np.linalg.norm(p - centre, axis=1), radius, atol=1e-6)
        # Both faces point out of the glass: outer outward, inner towards the bulb.
        assert (sign * np.einsum("ij,ij->i", normals_of(tris), tris.mean(1) - centre) > 0).all()
        assert (sign * np.einsum("ij,ij->i", mesh.normals, p - centre) > 0).all()
        assert materials_of(d, mesh)[0]["type"] == "dielectric" and materials_of(d, mesh)[0]["ior"] == 1.5
    (_, light), = d.lights
    assert light["type"] == "sphere" and light["radius"] == pytest.approx(0.01)
    np.testing.assert_allclose(light["position"], centre)
    assert light_power(d) == pytest.approx(10.0, rel=1e-6)
    cord, _, _ = world(d, "cord")
    assert cord[:, 2].max() == pytest.approx(2.5) and cord[:, 2].min() > 2.1  # hangs from the ceiling
    # The camera's central ray hits the mirror.
    eye, fwd = camera_ray(d)
    hit = eye + fwd * (1.49 - eye[1]) / fwd[1]
    assert -0.6 < hit[0] < 0.6 and 0.9 < hit[2] < 2.0


# -- rendering (once the engine has every material type) ---------------------------------------


def _engine_or_skip(data):
    pytest.importorskip("penumbra._core")
    import penumbra

    probe = penumbra.Scene()
    for name, mat in data.materials:
        try:
            probe.add_material(name, mat)
        except ValueError as e:
            if "not a material type" in str(e) or "unknown key" in str(e):
                pytest.skip(f"the engine does not take this material dict yet: {e}")
            raise
    return penumbra


@pytest.mark.parametrize("name", NEW)
def test_renders(scenes, name):
    d = scenes[name]
    penumbra = _engine_or_skip(d)
    res = penumbra.render(d.build(), "pt", spp=2, size=(16, 16))
    assert res.image.shape == (16, 16, 4) and np.isfinite(res.image).all()
    if name == "light-box":
        assert res.image[..., :3].mean() > 0.05

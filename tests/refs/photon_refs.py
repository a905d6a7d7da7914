"""References for the photon-mapping tests (``make refs``; not run by CI).

1. The pool-sphere reference for the caustic test.

``scenes/pool-sphere.usda`` (the pool lit by a 5 cm sphere light of 200 W) at
64x64, rendered by Penumbra's ``pt`` as K independent seeds of S spp each:
the floor caustic seen through the water (L S D S E) reaches ``pt`` only
when a path refracted out of the water hits the small sphere, so this needs
many samples (the per-seed region mean is heavy-tailed). Writes next to this
file ``pool-sphere-64-pt.npz``: ``mean`` f32[64,64,3], ``var_of_mean``
f32[64,64,3] (variance over seeds / K), ``region`` bool[64,64] (the caustic
region: pixels whose camera ray meets the water first, less the sphere
light's glints, which a point light cannot show: reference value above 4x
the region's median), ``meta`` (JSON). Used by tests/python/test_photon.py,
where ``sppm`` and ``pm`` render scenes/pool.usda (the point light) and must
match this region's mean.

2. ``bathroom-32-sppm.npz``: ``scenes/bathroom.usda`` at 32x32 by a long
``sppm`` render (``mean``, ``meta``), the reference of the equal-work test
(sppm against pt and bdpt). No unbiased method converges there in useful
time (every light path leaves a 1 cm bulb through a glass shell), so the
reference is sppm's own limit: many more photons than the tested render,
another seed; its caustic-free region mean is cross-checked against a bdpt
render (printed and stored in ``meta``).
"""

from __future__ import annotations

import datetime
import json
import os
import platform
import time

import numpy as np

NAME = "pool-sphere-64-pt"
SCENE = "scenes/pool-sphere.usda"


def seed_of(k: int) -> int:
    return 2_000_003 * (k + 1)


def make_pool_reference(out_dir: str, seeds: int = 32, spp: int = 1024, size: int = 64, threads: int = 0) -> dict:
    import penumbra  # noqa: PLC0415

    scene, _ = penumbra.load_usd(SCENE)
    t0 = time.time()
    imgs, region_means = [], []
    aov = None
    for k in range(seeds):
        r = penumbra.render(scene, "pt", spp=spp, size=(size, size), seed=seed_of(k), threads=threads)
        img = np.asarray(r.image[..., :3], dtype=np.float64)
        if not np.all(np.isfinite(img)):
            raise RuntimeError(f"seed {seed_of(k)}: non-finite pixels")
        if aov is None:
            aov = np.asarray(r.aovs["albedo"])
        imgs.append(img)
        print(f"  pool-sphere seed {k + 1}/{seeds}: {time.time() - t0:.0f} s, mean {img.mean():.4f}", flush=True)
    wall = time.time() - t0
    stack = np.stack(imgs)
    mean = stack.mean(axis=0)
    var_of_mean = stack.var(axis=0, ddof=1) / len(imgs)
    water = np.all(aov > 0.95, axis=-1)
    lum = mean.mean(axis=-1)
    region = water & (lum < 4.0 * np.median(lum[water]))
    per_seed = stack.mean(axis=-1)[:, region].mean(axis=1)
    meta = {
        "scene": SCENE,
        "size": [size, size],
        "method": "penumbra pt (NEE + MIS, max_depth -1, rr_depth 5), Sobol",
        "seeds": [seed_of(k) for k in range(seeds)],
        "spp_per_seed": spp,
        "spp_total": spp * seeds,
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "wall_seconds": round(wall, 1),
        "threads": threads,
        "machine": f"{platform.machine()}, {os.cpu_count()} cores",
        "region_pixels": int(region.sum()),
        "region_mean": float(per_seed.mean()),
        "region_mean_rel_se": float(per_seed.std(ddof=1) / np.sqrt(len(per_seed)) / per_seed.mean()),
    }
    np.savez_compressed(
        os.path.join(out_dir, NAME + ".npz"),
        mean=mean.astype(np.float32),
        var_of_mean=var_of_mean.astype(np.float32),
        region=region,
        meta=json.dumps(meta),
    )
    penumbra.write_exr(os.path.join(out_dir, NAME + ".exr"), mean.astype(np.float32), {})
    print(f"wrote {NAME}: region mean {meta['region_mean']:.5f} ± {100 * meta['region_mean_rel_se']:.2f} % "
          f"over {meta['region_pixels']} pixels, {wall:.0f} s", flush=True)
    return meta


def readme_section(meta: dict, cmd: str) -> str:
    return f"""
## {NAME}.npz / .exr

`{meta['scene']}` at {meta['size'][0]}x{meta['size'][1]}, rendered by Penumbra's `pt` ({meta['method']}):
the reference of the floor caustic for `tests/python/test_photon.py` (`sppm`, `pm` on the point-light
`pool.usda` must match the region mean within 5 %). Made by `tests/refs/photon_refs.py`.

| | |
|---|---|
| command | `{cmd}` |
| renders | {len(meta['seeds'])} seeds x {meta['spp_per_seed']} spp = {meta['spp_total']} spp per pixel |
| seeds | `2000003 * (k + 1)`, k = 0..{len(meta['seeds']) - 1} |
| date | {meta['date']} |
| time | {meta['wall_seconds']:.0f} s wall, {meta['threads'] or 'all'} thread(s) on {meta['machine']} |
| caustic region | {meta['region_pixels']} pixels (first hit the water, less the sphere light's glints > 4x the region median) |
| region mean | {meta['region_mean']:.5f}, relative standard error over seeds {100 * meta['region_mean_rel_se']:.2f} % |

Contents: `mean`, `var_of_mean` (as above), `region` bool[64,64], `meta` (JSON).
"""


BATH_NAME = "bathroom-32-sppm"
BATH_SCENE = "scenes/bathroom.usda"


def make_bathroom_reference(out_dir: str, passes: int = 512, photons: int = 50000, threads: int = 0) -> dict:
    import penumbra  # noqa: PLC0415

    scene, _ = penumbra.load_usd(BATH_SCENE)
    t0 = time.time()
    r = penumbra.render(scene, "sppm", spp=passes, size=(32, 32), seed=99991, threads=threads,
                        settings={"photons_per_pass": photons})
    mean = np.asarray(r.image[..., :3], dtype=np.float64)
    wall = time.time() - t0
    # cross-check: bdpt's mean away from the bright fixture
    b = np.asarray(penumbra.render(scene, "bdpt", spp=256, size=(32, 32), seed=5, threads=threads).image[..., :3])
    mask = (mean.max(-1) < 3) & (b.max(-1) < 3)
    ratio = float(mean[mask].mean() / b[mask].mean())
    meta = {
        "scene": BATH_SCENE,
        "size": [32, 32],
        "method": "penumbra sppm",
        "passes": passes,
        "photons_per_pass": photons,
        "seed": 99991,
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "wall_seconds": round(wall, 1),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores",
        "sppm_over_bdpt_256spp_mean_ratio": ratio,
        "cross_check_pixels": int(mask.sum()),
    }
    np.savez_compressed(os.path.join(out_dir, BATH_NAME + ".npz"), mean=mean.astype(np.float32), meta=json.dumps(meta))
    penumbra.write_exr(os.path.join(out_dir, BATH_NAME + ".exr"), mean.astype(np.float32), {})
    print(f"wrote {BATH_NAME}: {wall:.0f} s; sppm / bdpt mean ratio {ratio:.4f} over {mask.sum()} pixels", flush=True)
    return meta


def bathroom_readme_section(meta: dict, cmd: str) -> str:
    return f"""
## {BATH_NAME}.npz / .exr

`{meta['scene']}` at 32x32 by Penumbra's `sppm`, {meta['passes']} passes x {meta['photons_per_pass']} photons
(seed {meta['seed']}): the reference of the bathroom equal-work test in `tests/python/test_photon.py`.
No unbiased method gets there in useful time (pt cannot reach the 1 cm bulb through the glass shell at all),
so this is sppm's own limit at 80x the tested render's photons; cross-check: its mean over the
{meta['cross_check_pixels']} pixels away from the fixture is {meta['sppm_over_bdpt_256spp_mean_ratio']:.4f} x a
256 spp `bdpt` render's. Command `{cmd}`; made {meta['date']} in {meta['wall_seconds']:.0f} s on {meta['machine']}.
"""


def write_readme_sections(out_dir: str, sections: list[str]) -> None:
    """Replace the photon sections of README.md (after its marker) by `sections`."""
    path = os.path.join(out_dir, "README.md")
    text = open(path).read() if os.path.exists(path) else "# Reference images\n"
    head = text.split(MARKER)[0].rstrip("\n")
    with open(path, "w") as f:
        f.write(head + "\n\n" + MARKER + "\n" + "".join(sections))


MARKER = "<!-- photon references (tests/refs/photon_refs.py) -->"


def main(out_dir: str, threads: int = 0) -> None:
    cmd = "make refs   # = .venv/bin/python tests/refs/make_refs.py (then photon_refs.py)"
    pool = make_pool_reference(out_dir, threads=threads)
    bath = make_bathroom_reference(out_dir, threads=threads)
    write_readme_sections(out_dir, [readme_section(pool, cmd), bathroom_readme_section(bath, cmd)])


if __name__ == "__main__":
    import sys

    sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "python"))
    os.chdir(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
    main(os.path.dirname(os.path.abspath(__file__)))

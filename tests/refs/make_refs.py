"""Render the Mitsuba 3 reference for the cross-renderer test (``make refs``).

scenes/cornell-box.usda at 64x64, Mitsuba ``path`` integrator, rendered from
the very arrays Penumbra gets (``penumbra.usd.read_usd`` ->
``penumbra.anchors.render_mitsuba``), as K independent seeds of S spp each.
Writes, next to this file:

* ``cornell-box-64-mitsuba.npz``: ``mean`` f32[64,64,3] (mean of the K seed
  images) and ``var_of_mean`` f32[64,64,3] (sample variance over the seeds,
  ddof=1, divided by K), plus the settings;
* ``cornell-box-64-mitsuba.exr``: the mean, for viewing;
* ``README.md``: command, versions, spp, seeds, date and time taken.

Not run by CI (minutes on 2 cores). Uses ``llvm_ad_rgb`` when it works
(needs a libLLVM >= 16, e.g. Debian's ``libllvm19``), else ``scalar_rgb``
(about 3x slower).
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "python"))

from penumbra.anchors.mitsuba import (  # noqa: E402
    _import_mitsuba,
    mitsuba_available,
    mitsuba_versions,
    render_mitsuba,
)
from penumbra.usd import read_usd  # noqa: E402

SCENE = "scenes/cornell-box.usda"
NAME = "cornell-box-64-mitsuba"


def seed_of(k: int) -> int:
    """Seeds far apart, so that no two renders share a sampler stream."""
    return 1_000_003 * (k + 1)


def write_exr(path, img, variant):
    try:
        import penumbra  # noqa: PLC0415

        penumbra.write_exr(path, img, {})
        return "penumbra.write_exr"
    except Exception:  # no built engine: let Mitsuba write it
        mi = _import_mitsuba(variant)
        mi.Bitmap(np.ascontiguousarray(img, dtype=np.float32)).write(path)  # synchronous
        return "mitsuba.Bitmap.write"


def check_against_penumbra(sd, variant):
    """Cheap preflight: Mitsuba and Penumbra agree on a 32x32 Cornell box
    (not mirrored or flipped, same brightness within noise) before minutes of
    reference rendering are spent. Skipped when the engine is not built."""
    try:
        import penumbra  # noqa: PLC0415
    except Exception as e:  # noqa: BLE001
        print(f"  (no Penumbra to check against: {e})", flush=True)
        return None
    size = (32, 32)
    ours = np.asarray(penumbra.render(sd.build(), "pt", spp=256, size=size, seed=1).image)[:, :, :3]
    theirs = render_mitsuba(sd, size=size, spp=256, seed=1, variant=variant)

    def corr(a, b):
        return float(np.corrcoef(a.ravel(), b.ravel())[0, 1])

    c = corr(ours, theirs)
    c_lr = corr(ours, theirs[:, ::-1])
    c_ud = corr(ours, theirs[::-1])
    ratio = ours.mean(axis=(0, 1)) / theirs.mean(axis=(0, 1))
    red_left = ours[:, : size[0] // 4, 0].mean() > ours[:, -size[0] // 4 :, 0].mean()
    print(f"  preflight 32x32: corr {c:.4f} (mirrored {c_lr:.4f}, flipped {c_ud:.4f}), "
          f"mean ratio Penumbra/Mitsuba {np.round(ratio, 4).tolist()}, red wall left: {red_left}", flush=True)
    if not (c > max(c_lr, c_ud) and np.all(np.abs(ratio - 1) < 0.03) and red_left):
        raise RuntimeError("Mitsuba and Penumbra disagree on the Cornell box; not writing references")
    return {"corr": c, "corr_mirrored": c_lr, "corr_flipped": c_ud, "mean_ratio": ratio.tolist()}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=32, help="independent renders K (default 32)")
    ap.add_argument("--spp", type=int, default=4096, help="samples per pixel per render (default 4096)")
    ap.add_argument("--size", type=int, default=64)
    ap.add_argument("--variant", default=None, help="Mitsuba variant (default: llvm_ad_rgb if it works, else scalar_rgb)")
    ap.add_argument("--out", default=HERE)
    args = ap.parse_args(argv)

    variant = args.variant
    if variant is None:
        variant = "llvm_ad_rgb" if mitsuba_available("llvm_ad_rgb") else "scalar_rgb"
    os.chdir(ROOT)
    sd = read_usd(SCENE)
    size = (args.size, args.size)
    seeds = [seed_of(k) for k in range(args.seeds)]
    print(f"{NAME}: {SCENE} {size[0]}x{size[1]}, Mitsuba {variant}, {args.seeds} seeds x {args.spp} spp",
          flush=True)

    pre = check_against_penumbra(sd, variant)
    t0 = time.time()
    imgs = []
    render_s = 0.0
    for k, seed in enumerate(seeds):
        tm = {}
        img = render_mitsuba(sd, size=size, spp=args.spp, seed=seed, variant=variant, timings=tm)
        if not np.all(np.isfinite(img)):
            raise RuntimeError(f"seed {seed}: non-finite pixels")
        imgs.append(img.astype(np.float64))
        render_s += tm["render"]
        print(f"  seed {k + 1}/{args.seeds} ({seed}): {tm['render']:.1f} s, mean {img.mean(axis=(0, 1))}",
              flush=True)
    wall = time.time() - t0

    stack = np.stack(imgs)  # [K, H, W, 3]
    mean = stack.mean(axis=0)
    var_of_mean = stack.var(axis=0, ddof=1) / len(imgs)
    rel_se = np.sqrt(var_of_mean) / np.maximum(mean, 1e-6)

    os.makedirs(args.out, exist_ok=True)
    npz = os.path.join(args.out, NAME + ".npz")
    exr = os.path.join(args.out, NAME + ".exr")
    vers = mitsuba_versions()
    meta = {
        "scene": SCENE,
        "size": list(size),
        "variant": variant,
        "integrator": "path, max_depth=-1, rr_depth=5, box filter, independent sampler",
        "seeds": seeds,
        "spp_per_seed": args.spp,
        "spp_total": args.spp * len(seeds),
        "mitsuba": vers["mitsuba"],
        "drjit": vers["drjit"],
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "wall_seconds": round(wall, 1),
        "render_seconds": round(render_s, 1),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores",
    }
    np.savez_compressed(
        npz,
        mean=mean.astype(np.float32),
        var_of_mean=var_of_mean.astype(np.float32),
        meta=json.dumps(meta),
    )
    how_exr = write_exr(exr, mean.astype(np.float32), variant)

    img_mean = mean.mean(axis=(0, 1))
    cmd = "make refs   # = .venv/bin/python tests/refs/make_refs.py"
    extra = []
    if args.seeds != 32 or args.spp != 4096 or args.size != 64 or args.variant is not None:
        cmd = ".venv/bin/python tests/refs/make_refs.py " + " ".join(argv if argv is not None else sys.argv[1:])
    if pre is None:
        pre_text = "skipped (no built engine)."
    else:
        pre_text = (
            f"pixel correlation {pre['corr']:.4f} (against the mirrored image {pre['corr_mirrored']:.4f}, "
            f"the flipped one {pre['corr_flipped']:.4f}), image mean ratio Penumbra/Mitsuba "
            f"{' '.join(f'{r:.4f}' for r in pre['mean_ratio'])}."
        )
    readme = f"""# Reference images

Made by `tests/refs/make_refs.py`; used by `tests/python/test_cross_mitsuba.py`.
Not regenerated by CI.

## {NAME}.npz / .exr

`{SCENE}` at {size[0]}x{size[1]}, rendered by **Mitsuba {vers['mitsuba']}** (drjit {vers['drjit']}),
variant `{variant}`, from the same arrays Penumbra loads (`penumbra.usd.read_usd`
-> `penumbra.anchors.render_mitsuba`): integrator `path` (max_depth -1,
rr_depth 5, emitters visible), `box` filter, `independent` sampler.

| | |
|---|---|
| command | `{cmd}` |
| renders | {len(seeds)} independent seeds x {args.spp} spp = {args.spp * len(seeds)} spp per pixel |
| seeds | `1000003 * (k + 1)`, k = 0..{len(seeds) - 1} |
| date | {meta['date']} |
| time | {wall:.0f} s wall ({render_s:.0f} s in `mi.render`) on {meta['machine']} |
| image mean (RGB) | {img_mean[0]:.5f} {img_mean[1]:.5f} {img_mean[2]:.5f} |
| per-pixel relative standard error of the mean | median {np.median(rel_se):.4f}, 99th percentile {np.percentile(rel_se, 99):.4f} |

Contents of the `.npz`: `mean` f32[{size[1]},{size[0]},3] (mean of the seed images,
row 0 = top), `var_of_mean` f32[{size[1]},{size[0]},3] (variance over seeds, ddof 1,
divided by {len(seeds)}), `meta` (JSON of the settings above). The `.exr` holds the
mean only (written with {how_exr}).

Preflight before rendering (32x32, 256 spp each, Penumbra `pt` vs this Mitsuba
set-up): {pre_text}

Conventions checked when the anchor was written (see
`python/penumbra/anchors/mitsuba.py`): red wall on the image's left in both
renderers, image row 0 = top, front faces = (p1-p0)x(p2-p0) in both
(one-sided emitters dark from behind), point/sphere/rect/disk lights against
their analytic irradiance, camera fov/fov_axis/shift/orthographic extents, and
scenes/furnace.usda renders 2.50 in Mitsuba too.
""" + "\n".join(extra)
    readme_path = os.path.join(args.out, "README.md")
    # keep the other references' sections (cycles_materials.py, photon_refs.py): everything
    # from the first "<!-- ... references" marker on
    if os.path.exists(readme_path):
        old = open(readme_path).read()
        at = old.find("<!-- ")
        if at >= 0:
            readme = readme.rstrip("\n") + "\n\n" + old[at:]
    with open(readme_path, "w") as f:
        f.write(readme)
    print(f"wrote {npz} ({os.path.getsize(npz)} bytes), {exr}; {wall:.0f} s; image mean {img_mean}; "
          f"median rel. s.e. {np.median(rel_se):.4f}", flush=True)


if __name__ == "__main__":
    try:
        main()
    except BaseException:
        import traceback

        traceback.print_exc()
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(1)
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)  # Mitsuba's scalar variant can hang at interpreter exit

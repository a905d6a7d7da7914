"""Cross-check the committed pool-sphere reference (tests/refs/pool-sphere-64-pt.npz, a long
Penumbra `pt` render) with Mitsuba 3 on the same arrays (`make refs`; needs the bench deps):

    .venv/bin/python tests/refs/pool_mitsuba_check.py [SPP] [SEEDS]

Prints the Mitsuba/Penumbra ratio of the image mean and of the caustic-region mean (with both
standard errors) and the share of pixels with |z| < 3.29."""

import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "python"))

from penumbra.anchors.mitsuba import mitsuba_available, mitsuba_versions, render_mitsuba_subprocess  # noqa: E402
from penumbra.usd import read_usd  # noqa: E402


def main():
    spp = int(sys.argv[1]) if len(sys.argv) > 1 else 1024
    seeds = int(sys.argv[2]) if len(sys.argv) > 2 else 16
    variant = "llvm_ad_rgb" if mitsuba_available("llvm_ad_rgb") else "scalar_rgb"
    sd = read_usd(os.path.join(ROOT, "scenes", "pool-sphere.usda"))
    ref = np.load(os.path.join(ROOT, "tests", "refs", "pool-sphere-64-pt.npz"), allow_pickle=True)
    t0 = time.time()
    imgs = np.stack([render_mitsuba_subprocess(sd, size=(64, 64), spp=spp, seed=1000003 * (k + 1), variant=variant,
                                               max_depth=-1, rr_depth=5)[0] for k in range(seeds)]).astype(np.float64)
    mean, var = imgs.mean(0), imgs.var(0, ddof=1) / seeds
    a, va, region = ref["mean"].astype(np.float64), ref["var_of_mean"].astype(np.float64), ref["region"]
    ra, rb = a.mean(-1)[region].mean(), mean.mean(-1)[region].mean()
    se = lambda v, m: np.sqrt(v.mean(-1)[region].sum()) / region.sum() / m  # noqa: E731
    z = (mean - a) / np.sqrt(var + va + 1e-12)
    print(f"Mitsuba {mitsuba_versions()} {variant}, {seeds} x {spp} spp, {time.time() - t0:.0f} s")
    print(f"image mean ratio Mitsuba/Penumbra: {mean.mean() / a.mean():.4f}")
    print(f"caustic region ({region.sum()} px) mean ratio: {rb / ra:.4f} "
          f"(s.e. Penumbra {se(va, ra):.2%}, Mitsuba {se(var, rb):.2%})")
    print(f"pixels with |z| < 3.29: {(np.abs(z) < 3.29).mean():.4%}")


if __name__ == "__main__":
    main()

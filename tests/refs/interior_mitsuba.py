"""The Mitsuba 3 reference of ``scenes/blender-interior.usda`` (``make refs``): 64x48,
integrator ``path`` (max_depth -1, rr_depth 5), rendered from the arrays Penumbra loads
(``penumbra.usd.read_usd`` → ``penumbra.anchors.render_mitsuba``) as K seeds of S spp.
Writes ``blender-interior-48-mitsuba.npz`` (``mean``, ``var_of_mean`` over the seeds, ``meta``)
next to this file and its row in README.md; used by ``tests/python/test_interior.py``.

    .venv/bin/python tests/refs/interior_mitsuba.py [K] [S]
"""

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

from penumbra.anchors.mitsuba import mitsuba_available, mitsuba_versions, render_mitsuba_subprocess  # noqa: E402
from penumbra.usd import read_usd  # noqa: E402

NAME = "blender-interior-48-mitsuba"
SIZE = (64, 48)


def main():
    k = int(sys.argv[1]) if len(sys.argv) > 1 else 8
    s = int(sys.argv[2]) if len(sys.argv) > 2 else 1024
    variant = "llvm_ad_rgb" if mitsuba_available("llvm_ad_rgb") else "scalar_rgb"
    sd = read_usd(os.path.join(ROOT, "scenes", "blender-interior.usda"))
    t0 = time.time()
    imgs = []
    for j in range(k):
        img, _ = render_mitsuba_subprocess(sd, spp=s, seed=1_000_003 * (j + 1), size=SIZE, variant=variant,
                                           max_depth=-1, rr_depth=5)
        imgs.append(np.asarray(img, dtype=np.float64)[..., :3])
        print(f"  seed {j + 1}/{k}: {time.time() - t0:.0f} s", flush=True)
    a = np.stack(imgs)
    mean, var = a.mean(0), a.var(0, ddof=1) / k
    meta = {"scene": "scenes/blender-interior.usda", "size": SIZE, "seeds": k, "spp_per_seed": s,
            "variant": variant, "versions": mitsuba_versions(),
            "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
            "seconds": round(time.time() - t0, 1), "machine": f"{platform.machine()}, {os.cpu_count()} cores"}
    np.savez_compressed(os.path.join(HERE, NAME + ".npz"), mean=mean.astype(np.float32),
                        var_of_mean=var.astype(np.float32), meta=json.dumps(meta))
    print(json.dumps(meta))


if __name__ == "__main__":
    main()

"""pt references of the Principled scene variants (64x64, 16384 spp, seed 99) for
tests/python/test_principled_caching.py. `make refs` runs this (about 15 minutes on
2 cores); the committed files were made by it at the commit that added it."""

import os
import subprocess
import sys

import numpy as np

import penumbra

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENES = ["cornell-box-principled", "sunlit-room-principled"]
SPP, SEED, SIZE = 16384, 99, (64, 64)


def save(name, img):
    rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()
    np.savez_compressed(os.path.join(ROOT, "tests", "refs", f"{name}-64-pt.npz"), mean=img.astype(np.float32), spp=SPP,
                        seed=SEED, command=f"python tests/refs/principled_refs.py (penumbra {rev})")


def main(names):
    for name in names:
        scene, _ = penumbra.load_usd(os.path.join(ROOT, "scenes", f"{name}.usda"))
        img = penumbra.render(scene, "pt", spp=SPP, size=SIZE, seed=SEED).image[..., :3]
        save(name, img)
        print("wrote", name, flush=True)


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--from-npy":  # arrays rendered by this script's settings elsewhere
        for name in SCENES:
            save(name, np.load(os.path.join(sys.argv[2], f"{name}-pt16384.npy")))
    else:
        main(sys.argv[1:] or SCENES)

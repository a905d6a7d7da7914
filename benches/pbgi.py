"""Point-based GI at equal time (part of `make bench`).

For cornell-box (the committed Mitsuba 3 reference) and sunlit-room (the
committed 8192-spp pt reference) at 64x64: `pt` at budgets T/8 … T fixes its
error-time curve (rel_mse ~ c / t, as benches/ic.py); `pbgi` (automatic
bounces, and one bounce) at 4 spp gives its time, rel_mse, mean ratio (the
bias), the time pt needs for that rel_mse and the speed-up; then `pbgi`, `ic`
(defaults) and `pt` at equal time T/8. The cloud's figures: points, surfels,
octree build time, bytes per surfel, gathers per second. Table:
out/bench-pbgi.md (`--quick`: T = 1 s; `--only=<scene>`: one scene).
"""

from __future__ import annotations

import os
import sys

import numpy as np

import penumbra

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ic import pt_time_for, rel_mse  # noqa: E402  (one error measure and one pt curve for the benches)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SIZE = (64, 64)
SCENES = {"cornell-box": "cornell-box-64-mitsuba.npz", "sunlit-room": "sunlit-room-64-pt.npz"}
VARIANTS = [("pbgi (auto bounces)", {}), ("pbgi (1 bounce)", {"bounces": 1})]


def main(argv=None):
    args = argv if argv is not None else sys.argv[1:]
    total = 1.0 if "--quick" in args else 8.0
    budgets = [total / 8, total / 4, total / 2, total]
    eq_t = total / 8
    lines = [f"| scene | method | spp | seconds | rel_mse | mean ratio | pt needs (s) | speed-up | rel_mse at {eq_t:g} s | "
             f"÷ pt at {eq_t:g} s | points | surfels | octree s | bytes/surfel | bounces | gathers/s |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    only = [a.split("=", 1)[1] for a in args if a.startswith("--only=")]
    for name, ref_file in SCENES.items():
        if only and name not in only:
            continue
        scene, _ = penumbra.load_usd(os.path.join(ROOT, "scenes", f"{name}.usda"))
        ref = np.load(os.path.join(ROOT, "tests", "refs", ref_file))["mean"].astype(np.float32)
        curve = []
        for t in budgets:
            r = penumbra.render(scene, "pt", time=t, size=SIZE, seed=1)
            curve.append((r.report["seconds"]["render"], rel_mse(r.image, ref), r.report["spp"]))
        pt_eq = curve[0][1]
        lines.append(f"| {name} | pt | {curve[-1][2]} | {curve[-1][0]:.2f} | {curve[-1][1]:.3e} | | | 1 | {pt_eq:.3e} | 1.000 "
                     f"| | | | | | |")
        for label, s in VARIANTS:
            r = penumbra.render(scene, "pbgi", spp=4, size=SIZE, seed=1, settings=s)
            m = r.report["method_stats"]
            secs, err = r.report["seconds"]["render"], rel_mse(r.image, ref)
            mean = float(np.mean(penumbra.error_metrics(r.image[..., :3], ref)["mean_ratio"]))
            need = pt_time_for(curve, err)
            q = penumbra.render(scene, "pbgi", time=eq_t, size=SIZE, seed=1, settings=s)
            e_eq = rel_mse(q.image, ref)
            lines.append(f"| {name} | {label} | 4 | {secs:.2f} | {err:.3e} | {mean:.4f} | {need:.2f} | {need / secs:.2f} | "
                         f"{e_eq:.3e} | {e_eq / pt_eq:.3f} | {m['points']} | {m['surfels']} | {m['octree_seconds']:.4f} | "
                         f"{m['bytes_per_surfel']:.0f} | {m['bounces']} | {m['gathers_per_second']:.0f} |")
        q = penumbra.render(scene, "ic", time=eq_t, size=SIZE, seed=1)
        e_eq = rel_mse(q.image, ref)
        lines.append(f"| {name} | ic (defaults) | {q.report['spp']} | | | | | | {e_eq:.3e} | {e_eq / pt_eq:.3f} | | | | | | |")
    table = "\n".join(lines)
    print(table)
    out_dir = os.path.join(ROOT, "out")
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "bench-pbgi.md"), "w") as f:
        f.write(table + "\n")


if __name__ == "__main__":
    main()

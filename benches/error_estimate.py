"""The render's own error estimate against the truth, over time (part of `make bench`).

For three scenes with committed pt references (64x64: the Principled Cornell box, the
Principled sunlit room, the pool with a sphere light) and the methods pt, bdpt, mlt and sppm, each
method renders at a geometric series of sample counts; the table gives per render its seconds,
the true rel_mse against the reference (the pool: over the reference's region, which leaves out
30 pixels its own noise makes unreliable; the estimate is over the whole image), the estimate (`report["error_estimate"]`, no
reference) and their ratio. For sppm the estimate sees only the camera-path half (its `kind`
says "variance only"): its ratio shows how much of sppm's error it cannot see. One plot per
scene: out/bench-error-estimate-<scene>.png (true solid, estimated dashed, and the estimate's
own curve over the passes of the largest render, dotted). Table: out/bench-error-estimate.md.
`mlt`'s halves are its chains (even / odd); the normalisation b is shared by both, so its
error is not in the estimate (it reads low where b is uncertain: the pool's caustics).
Adaptive sampling (off by default) is measured in tests/python/test_error_estimate.py.
"""

from __future__ import annotations

import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "python"))

SCENES = [("cornell-box-principled", "cornell-box-principled-64-pt"),
          ("sunlit-room-principled", "sunlit-room-principled-64-pt"),
          ("pool-sphere", "pool-sphere-64-pt")]
METHODS = {"pt": [4, 16, 64, 256], "bdpt": [4, 16, 64], "mlt": [4, 16, 64], "sppm": [4, 16, 64, 256]}
# mlt: paths as long as the pt references have them, a small bootstrap (spp = mutations per pixel)
SETTINGS = {"mlt": {"max_depth": 64, "bootstrap": 20000}}
SIZE = (64, 64)


def rel_mse(img, ref, region=None):
    """rel_mse against the reference, over its `region` where it has one (the pool's
    reference leaves out the pixels its own noise makes unreliable)."""
    img = np.asarray(img, dtype=np.float64)[..., :3]
    e = (img - ref) ** 2 / (ref.astype(np.float64) ** 2 + 1e-2)
    return float(e[region].mean() if region is not None else e.mean())


def run(quick=False):
    import penumbra  # noqa: PLC0415

    rows = []
    curves = {}
    for name, refname in SCENES:
        scene, _ = penumbra.load_usd(os.path.join(ROOT, "scenes", f"{name}.usda"))
        z = np.load(os.path.join(ROOT, "tests", "refs", f"{refname}.npz"))
        ref, region = z["mean"], (z["region"] if "region" in z.files else None)
        for method, spps in METHODS.items():
            for spp in spps[:2] if quick else spps:
                res = penumbra.render(scene, method, spp=spp, size=SIZE, seed=17, threads=0,
                                      settings=SETTINGS.get(method, {}))
                est = res.report["error_estimate"]
                rows.append({"scene": name, "method": method, "spp": spp,
                             "seconds": res.report["seconds"]["render"], "true": rel_mse(res.image, ref, region),
                             "estimated": est["rel_mse"], "kind": est["kind"]})
                curves[(name, method)] = est["curve"]
                print(f"  {name} {method} {spp}: true {rows[-1]['true']:.3g} est {est['rel_mse']:.3g}",
                      file=sys.stderr, flush=True)
    return rows, curves


def table(rows) -> str:
    lines = ["| scene | method | spp | seconds | true rel_mse | estimated | est ÷ true | kind |",
             "|---|---|---:|---:|---:|---:|---:|---|"]
    for r in rows:
        ratio = r["estimated"] / r["true"] if r["estimated"] and r["true"] > 0 else float("nan")
        lines.append(f"| {r['scene']} | {r['method']} | {r['spp']} | {r['seconds']:.2f} | {r['true']:.3g} | "
                     f"{r['estimated']:.3g} | {ratio:.2f} | {r['kind']} |")
    return "\n".join(lines)


def plot(rows, curves, out_dir):
    try:
        import matplotlib  # noqa: PLC0415

        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt  # noqa: PLC0415
    except ImportError:
        print("matplotlib missing: no plots", file=sys.stderr)
        return []
    written = []
    for name, _ in SCENES:
        fig, ax = plt.subplots(figsize=(6, 4.5))
        for i, method in enumerate(METHODS):
            rs = [r for r in rows if r["scene"] == name and r["method"] == method]
            if not rs:
                continue
            c = f"C{i}"
            ax.loglog([r["seconds"] for r in rs], [r["true"] for r in rs], "o-", color=c, label=f"{method} true")
            ax.loglog([r["seconds"] for r in rs], [r["estimated"] for r in rs], "s--", color=c,
                      label=f"{method} estimated")
            cv = [p for p in curves.get((name, method), []) if p[2]]
            if cv:
                ax.loglog([p[0] for p in cv], [p[2] for p in cv], ":", color=c, alpha=0.6)
        ax.set_xlabel("seconds")
        ax.set_ylabel("rel_mse")
        ax.set_title(f"{name}: estimated vs true error")
        ax.legend(fontsize=7)
        path = os.path.join(out_dir, f"bench-error-estimate-{name}.png")
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    return written


def main():
    quick = "--quick" in sys.argv
    rows, curves = run(quick)
    text = "## Error estimate against the truth (64x64)\n\n" + table(rows)
    print(text)
    out_dir = os.path.join(ROOT, "out")
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "bench-error-estimate.md"), "w") as f:
        f.write(text + "\n")
    for p in plot(rows, curves, out_dir):
        print(f"wrote {p}", file=sys.stderr)


if __name__ == "__main__":
    main()

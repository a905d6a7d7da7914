"""Equal-time comparison of GI methods: error against time (``penumbra compare``).

Each method renders the scene at a geometric series of time budgets (by default
T/16, T/8, T/4, T/2, T), every render with the same seed, and each image's error
against a reference is computed with :func:`penumbra.error_metrics`. The result
is a JSON-able dict; :func:`format_table` prints it (Markdown) and
:func:`plot` draws rel_mse against seconds on log–log axes (matplotlib, imported
only there).

    result = compare(scene, ["pt", "ao"], reference, budgets(4.0), size=(128, 128))
    print(format_table(result)); plot(result, "out.png")

Time is the engine's own ``seconds.total`` of each render (build + render); the
budget is what was asked. Because every budget uses the same seed, the series of
one method is one convergence sequence (a shorter render's samples are a prefix
of a longer one's), so its curve is smooth rather than independent points.

A reference rendered here (:func:`render_reference`) uses a different seed from
the compared renders (seed + 1 by default), otherwise a method would be compared
against a continuation of its own samples and its error under-estimated.
"""

from __future__ import annotations

import math
import time as _time
from typing import Callable, Optional

import numpy as np

#: Error metric on the y axis and in the table.
METRIC = "rel_mse"


def budgets(total: float, steps: int = 5) -> list[float]:
    """``steps`` time budgets halving down from ``total``: [T/2^(steps-1), …, T/2, T]."""
    if not total > 0:
        raise ValueError(f"time budget must be > 0, got {total}")
    if steps < 1:
        raise ValueError(f"steps must be >= 1, got {steps}")
    return [total / 2 ** (steps - 1 - k) for k in range(steps)]


def render_reference(scene, method: str = "pt", spp: Optional[int] = 1024, size=(256, 256), seed: int = 1,
                     threads: int = 0, settings: Optional[dict] = None, on_progress: Optional[Callable] = None,
                     time: Optional[float] = None):
    """A long render to compare against (``spp`` samples, or a ``time`` budget): returns ``(image, report)``."""
    import penumbra

    if time is not None:
        spp = None
    res = penumbra.render(scene, method, spp=spp, time=time, size=tuple(size), seed=seed, threads=threads,
                          settings=settings or {}, on_progress=on_progress)
    return res.image, res.report


def compare(
    scene,
    methods: list[str],
    reference: np.ndarray,
    times: list[float],
    size=None,
    seed: int = 0,
    threads: int = 0,
    settings: Optional[dict] = None,
    on_point: Optional[Callable[[str, dict], None]] = None,
    scene_name: str = "",
) -> dict:
    """Render every method at every budget in ``times`` (seconds) and measure the error.

    ``reference`` is f32[H, W, C]; ``size`` (w, h) defaults to the reference's.
    ``settings`` maps a method id to its parameter dict. ``on_point(method, point)``
    is called after each render. Returns the result dict (see :func:`format_table`).
    """
    import penumbra

    if not methods:
        raise ValueError("no methods to compare")
    reference = np.asarray(reference, dtype=np.float32)
    if reference.ndim != 3 or reference.shape[2] < 3:
        raise ValueError(f"reference must be [H, W, 3 or 4], got shape {reference.shape}")
    ref_size = (int(reference.shape[1]), int(reference.shape[0]))
    size = tuple(size) if size is not None else ref_size
    if tuple(size) != ref_size:
        raise ValueError(f"reference is {ref_size[0]}x{ref_size[1]}, image is {size[0]}x{size[1]}")
    times = [float(t) for t in times]
    if not times or min(times) <= 0:
        raise ValueError(f"time budgets must be > 0, got {times}")
    settings = settings or {}
    out = {
        "scene": scene_name,
        "size": list(size),
        "seed": int(seed),
        "metric": METRIC,
        "budgets": times,
        "methods": [],
    }
    for method in methods:
        entry = {"id": method, "settings": dict(settings.get(method, {})), "points": []}
        for budget in times:
            t0 = _time.perf_counter()
            res = penumbra.render(scene, method, time=budget, size=size, seed=seed, threads=threads,
                                  settings=settings.get(method, {}))
            wall = _time.perf_counter() - t0
            rep = res.report
            err = penumbra.error_metrics(res.image, reference)
            rays = rep.get("rays") or {}
            point = {
                "budget": budget,
                "seconds": float((rep.get("seconds") or {}).get("total", wall)),
                "wall_seconds": wall,
                "spp": rep.get("spp"),
                "rays": rays.get("total"),
                "rays_per_second": rays.get("per_second"),
                "rel_mse": float(err["rel_mse"]),
                # the render's own estimate (no reference), beside the truth
                "est_rel_mse": (rep.get("error_estimate") or {}).get("rel_mse"),
                "est_kind": (rep.get("error_estimate") or {}).get("kind"),
                "smape": float(err["smape"]),
                "mse": float(err["mse"]),
                "bad_samples": rep.get("bad_samples", 0),
            }
            entry["points"].append(point)
            if on_point is not None:
                on_point(method, point)
        out["methods"].append(entry)
    out["rows"] = table_rows(out)
    return out


def table_rows(result: dict) -> list[dict]:
    """One row per method at the largest budget, with the equal-time ratio to the first method.

    ``ratio`` = rel_mse(method) / rel_mse(first method) at the same budget: below 1 the
    method is better at equal time (its error is that fraction of the first's).
    """
    rows = []
    first = None
    for entry in result["methods"]:
        p = entry["points"][-1]
        if first is None:
            first = p[METRIC]
        ratio = p[METRIC] / first if first and first > 0 else (1.0 if p[METRIC] == first else math.inf)
        rows.append({
            "method": entry["id"],
            "budget": p["budget"],
            "spp": p["spp"],
            "seconds": p["seconds"],
            "rays_per_second": p["rays_per_second"],
            METRIC: p[METRIC],
            "est_rel_mse": p.get("est_rel_mse"),
            "ratio": ratio,
            "slope": convergence_slope(entry["points"]),
        })
    return rows


CSV_FIELDS = ["method", "budget", "seconds", "wall_seconds", "spp", "rays", "rays_per_second",
              "rel_mse", "est_rel_mse", "est_kind", "smape", "mse", "bad_samples"]


def write_csv(result: dict, path):
    """Every measured point, one row per (method, budget)."""
    import csv

    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=CSV_FIELDS)
        w.writeheader()
        for entry in result["methods"]:
            for p in entry["points"]:
                w.writerow({"method": entry["id"], **{k: p.get(k) for k in CSV_FIELDS[1:]}})


def convergence_slope(points: list[dict]) -> Optional[float]:
    """Least-squares slope of log(rel_mse) against log(seconds); about −1 for an unbiased method."""
    xs = [p["seconds"] for p in points if p["seconds"] > 0 and p[METRIC] > 0]
    ys = [p[METRIC] for p in points if p["seconds"] > 0 and p[METRIC] > 0]
    if len(xs) < 2 or max(xs) <= min(xs):
        return None
    return float(np.polyfit(np.log(xs), np.log(ys), 1)[0])


def format_table(result: dict) -> str:
    """A Markdown table: method, spp, seconds, rays/s, rel_mse at the largest budget (true, and the
    render's own estimate without the reference), ratio, slope."""
    rows = result.get("rows") or table_rows(result)
    first = rows[0]["method"] if rows else "-"
    budget = rows[0]["budget"] if rows else 0.0
    head = ["method", "spp", "seconds", "rays/s", f"rel_mse @ {budget:g} s", "est. rel_mse", f"÷ {first}", "slope"]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join(["---"] + ["---:"] * (len(head) - 1)) + "|"]
    for r in rows:
        cells = [
            r["method"],
            "-" if r["spp"] is None else str(r["spp"]),
            f"{r['seconds']:.3f}",
            "-" if r["rays_per_second"] is None else _si(r["rays_per_second"]),
            f"{r[METRIC]:.4g}",
            "-" if r.get("est_rel_mse") is None else f"{r['est_rel_mse']:.4g}",
            f"{r['ratio']:.3g}",
            "-" if r["slope"] is None else f"{r['slope']:.2f}",
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _si(x: float) -> str:
    for unit, k in (("G", 1e9), ("M", 1e6), ("k", 1e3)):
        if abs(x) >= k:
            return f"{x / k:.3g}{unit}"
    return f"{x:.3g}"


def require_matplotlib():
    """Import matplotlib with a headless backend, or raise ImportError with what to do."""
    try:
        import matplotlib

        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt  # noqa: F401
    except ImportError as e:
        raise ImportError(
            f"plotting needs matplotlib, which is not installed ({e}); "
            "`pip install matplotlib` (it comes with `make bench`) or leave out --plot"
        ) from None
    return matplotlib


def plot(result: dict, path, title: Optional[str] = None):
    """Draw rel_mse against seconds (log–log), one line per method, with a 1/t guide; save to ``path``."""
    require_matplotlib()
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter, NullLocator

    fig, ax = plt.subplots(figsize=(6.4, 4.8), dpi=100)
    try:
        for entry in result["methods"]:
            pts = [p for p in entry["points"] if p["seconds"] > 0 and p[METRIC] > 0]
            if not pts:
                continue
            ax.loglog([p["seconds"] for p in pts], [p[METRIC] for p in pts], marker="o", label=entry["id"])
        first = next((e["points"] for e in result["methods"] if e["points"]), [])
        first = [p for p in first if p["seconds"] > 0 and p[METRIC] > 0]
        if len(first) >= 2:
            t0, e0 = first[0]["seconds"], first[0][METRIC]
            ts = np.array([first[0]["seconds"], first[-1]["seconds"]])
            ax.loglog(ts, e0 * t0 / ts, "k--", lw=0.8, alpha=0.5, label="∝ 1/t")
        budgets_ = sorted(result.get("budgets") or [])
        if budgets_:  # ticks at the budgets, plain numbers, no crowded minor labels
            ax.xaxis.set_major_locator(FixedLocator(budgets_))
            ax.xaxis.set_minor_locator(NullLocator())
            ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        ax.yaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel("seconds (ticks: the budgets)")
        ax.set_ylabel("relMSE (ε = 0.01)")
        w, h = result.get("size", ["?", "?"])
        ax.set_title(title or f"{result.get('scene') or 'scene'} — {w}×{h}, seed {result.get('seed', 0)}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
        fig.tight_layout()
        fig.savefig(str(path))
    finally:
        plt.close(fig)

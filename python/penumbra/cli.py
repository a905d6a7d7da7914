"""The ``penumbra`` command line: ``render``, ``compare``, ``info`` and ``methods``.

    penumbra render SCENE.usd[a|c] [-m METHOD] [--spp N | --time SECONDS] [--target-error X] [--size WxH]
                    [--seed N] [--threads N] [-o OUT.exr] [--png OUT.png] [--report OUT.json]
                    [--reference REF.exr] [--set KEY=VALUE ...]
    penumbra compare SCENE --methods pt,lt,bdpt (--reference REF.exr | --reference-method pt
                    --reference-spp N [--save-reference OUT.exr]) (--time SECONDS [--steps 5] |
                    --times 1,2,4) [--size WxH] [--seed N] [--threads N] [--plot OUT.png]
                    [--json OUT.json] [--set [METHOD.]KEY=VALUE ...]
    penumbra info SCENE [--json]
    penumbra methods [--json]

Exit status: 0 on success, 2 on bad input (one line on stderr, no traceback),
1 on an engine failure, 130 when interrupted. Load warnings go to stderr as
``warning: ...``; the progress bar goes to stderr when it is a terminal.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
import time

MAX_SIDE = 16384
MAX_PIXELS = 2**27
DEFAULT_SIZE = (256, 256)


class UsageError(Exception):
    """Bad input: reported as one line on stderr, exit status 2."""


class _Parser(argparse.ArgumentParser):
    """One-line errors; with ``show_methods``, help ends with the method parameter table."""

    show_methods = False

    def error(self, message):  # one line instead of usage + message
        raise UsageError(f"{message} (see `{self.prog} --help`)")

    def format_help(self):
        text = super().format_help()
        if not self.show_methods:
            return text
        try:
            table = format_methods(_engine().methods())
        except Exception as e:  # help must work without a built engine
            return text + f"\n(method parameters unavailable: {e})\n"
        return text + "\nmethods and their --set parameters:\n" + table + "\n"


def main(argv=None) -> int:
    """Run the CLI; returns the exit status (console script ``penumbra``)."""
    try:
        args = _parser().parse_args(argv)
        return args.func(args)
    except (UsageError, OSError, ValueError, NotImplementedError) as e:
        return _fail(e, 2)
    except RuntimeError as e:
        return _fail(e, 1)
    except KeyboardInterrupt:
        return _fail("interrupted", 130)


def _fail(e, code: int) -> int:
    msg = " ".join(str(e).split()) or type(e).__name__
    print(f"penumbra: error: {msg}", file=sys.stderr)
    return code


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="penumbra", description="Penumbra: global-illumination methods side by side.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    r = sub.add_parser(
        "render",
        help="render a USD scene",
        description="Render a USD scene; writes EXR / PNG / JSON report.",
    )
    r.show_methods = True  # the --set keys
    r.add_argument("scene", help="USD file (.usd, .usda, .usdc, .usdz)")
    r.add_argument("-m", "--method", default="pt",
                   help="method id (default pt; see `penumbra methods`), or auto: chosen from the scene analysis")
    budget = r.add_mutually_exclusive_group()
    budget.add_argument("--spp", type=_positive(int), help="samples per pixel")
    budget.add_argument("--time", type=_positive(float), metavar="SECONDS", help="time budget in seconds")
    r.add_argument("--target-error", type=_positive(float), metavar="RELMSE",
                   help="stop once the estimated rel_mse (the report's error_estimate) is at most this, "
                   "checked after every pass; with --spp/--time whichever comes first")
    r.add_argument("--light-passes", action="store_true",
                   help="write Blender's light passes (DiffDir ... Env) and the lecture's path classes as AOVs (pt)")
    r.add_argument("--lpe", action="append", default=[], metavar="NAME=EXPR",
                   help="a light-path expression pass, e.g. caustics='C D S+ L' (repeatable; pt)")
    r.add_argument("--size", metavar="WxH", help="image size (default: the file's resolution, else 256x256)")
    r.add_argument("--seed", type=_non_negative(int), default=0, help="random seed (default 0)")
    r.add_argument("--frame", type=float, metavar="T",
                    help="USD time code to read time samples at (default: the stage's start time code)")
    r.add_argument("--subdivision-level", type=_non_negative(int), default=None, metavar="N",
                    help="refinement steps of subdivision-surface meshes (default 2; 0 = their cage)")
    r.add_argument("--threads", type=_non_negative(int), default=0, help="worker threads (0 = all cores)")
    r.add_argument("-o", "--output", metavar="OUT.exr", help="EXR output (image + AOVs)")
    r.add_argument("--png", metavar="OUT.png", help="PNG output (tone-mapped sRGB)")
    r.add_argument("--report", metavar="OUT.json", help="JSON report output")
    r.add_argument("--reference", metavar="REF.exr", help="reference image: adds `error` to the report")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="method parameter (repeatable; the table below / `penumbra methods`)")
    r.set_defaults(func=cmd_render)

    c = sub.add_parser(
        "compare",
        help="equal-time error of several methods against a reference",
        description="Render each method at a geometric series of time budgets (T/2^(steps-1) ... T, one seed) "
        "and measure rel_mse against a reference; prints a Markdown table (spp, seconds, rays/s, rel_mse at T, "
        "rel_mse divided by the first method's at equal time, log-log slope) and can plot error against time.",
    )
    c.show_methods = True
    c.add_argument("scene", help="USD file")
    c.add_argument("--methods", required=True, metavar="M1,M2,...", help="method ids, comma-separated")
    c.add_argument("--reference", metavar="REF.exr", help="reference image (same size as the renders)")
    c.add_argument("--reference-method", metavar="METHOD",
                   help="without --reference: render the reference first with this unbiased method (default pt)")
    c.add_argument("--reference-spp", type=_positive(int), metavar="N", help="samples per pixel of that reference")
    c.add_argument("--reference-time", type=_positive(float), metavar="SECONDS",
                   help="time budget of that reference when --reference-spp is not given "
                        "(default: 16 x the largest budget)")
    c.add_argument("--reference-seed", type=_non_negative(int), metavar="N",
                   help="seed of that reference (default: --seed + 1, independent of the compared renders)")
    c.add_argument("--save-reference", metavar="OUT.exr", help="write the rendered reference here")
    tb = c.add_mutually_exclusive_group(required=True)
    tb.add_argument("--time", type=_positive(float), metavar="SECONDS", help="largest time budget T per method")
    tb.add_argument("--times", metavar="T1,T2,...", help="explicit time budgets in seconds")
    c.add_argument("--steps", type=_positive(int), default=5, help="budgets with --time: T/2^(steps-1) ... T (default 5)")
    c.add_argument("--size", metavar="WxH", help="image size (default: the reference's, else the file's, else 256x256)")
    c.add_argument("--seed", type=_non_negative(int), default=0, help="random seed of every compared render (default 0)")
    c.add_argument("--frame", type=float, metavar="T",
                    help="USD time code to read time samples at (default: the stage's start time code)")
    c.add_argument("--subdivision-level", type=_non_negative(int), default=None, metavar="N",
                    help="refinement steps of subdivision-surface meshes (default 2; 0 = their cage)")
    c.add_argument("--threads", type=_non_negative(int), default=0, help="worker threads (0 = all cores)")
    c.add_argument("--plot", metavar="OUT.png", help="error against time, log-log (needs matplotlib)")
    c.add_argument("--json", metavar="OUT.json", help="every measured point as JSON")
    c.add_argument("-o", "--output-dir", metavar="DIR",
                   help="write DIR/table.md, DIR/points.csv, DIR/compare.json, DIR/plot.png "
                        "(and DIR/reference.exr when the reference is rendered here)")
    c.add_argument("--set", action="append", default=[], metavar="[METHOD.]KEY=VALUE",
                   help="method parameter; without METHOD. it applies to every listed method that has KEY")
    c.set_defaults(func=cmd_compare)

    i = sub.add_parser("info", help="count what a USD scene contains", description="Load a scene, print counts.")
    i.add_argument("scene")
    i.add_argument("--frame", type=float, metavar="T",
                    help="USD time code to read time samples at (default: the stage's start time code)")
    i.add_argument("--subdivision-level", type=_non_negative(int), default=None, metavar="N",
                    help="refinement steps of subdivision-surface meshes (default 2; 0 = their cage)")
    i.add_argument("--json", action="store_true", help="print JSON")
    i.set_defaults(func=cmd_info)

    m = sub.add_parser("methods", help="list methods and their parameters", description="List methods.")
    m.add_argument("--json", action="store_true", help="print JSON")
    m.set_defaults(func=cmd_methods)
    return p


def _checked(kind, ok, need: str):
    """An argparse type: ``kind(s)`` that must satisfy ``ok`` (``need`` says how)."""
    def parse(s):
        try:
            v = kind(s)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not a {kind.__name__}: {s!r}") from None
        if not ok(v):
            raise argparse.ArgumentTypeError(f"must be {need}: {s!r}")
        return v

    return parse


def _positive(kind):
    return _checked(kind, lambda v: v > 0, "> 0")


def _non_negative(kind):
    return _checked(kind, lambda v: v >= 0, ">= 0")


def _engine():
    try:
        import penumbra
    except ImportError as e:
        raise RuntimeError(f"the penumbra engine is not importable ({e}); run `make build`") from None
    return penumbra


# -- size and settings --------------------------------------------------------


def parse_size(text: str) -> tuple[int, int]:
    """``"WxH"`` → ``(w, h)``; refuses absurd sizes (UsageError)."""
    mt = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text)
    if not mt:
        raise UsageError(f"bad --size {text!r}: expected WxH, e.g. 256x256")
    return check_size(int(mt.group(1)), int(mt.group(2)))


def check_size(w: int, h: int) -> tuple[int, int]:
    if w < 1 or h < 1:
        raise UsageError(f"bad image size {w}x{h}: both sides must be >= 1")
    if w > MAX_SIDE or h > MAX_SIDE or w * h > MAX_PIXELS:
        raise UsageError(f"image size {w}x{h} is too large (max {MAX_SIDE} per side, {MAX_PIXELS} pixels)")
    return w, h


def parse_value(text: str):
    """A --set value as bool, int, float or str (in that order)."""
    low = text.strip().lower()
    if low in ("true", "false"):
        return low == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


_BOOL_WORDS = {"true": True, "yes": True, "on": True, "1": True, "false": False, "no": False, "off": False, "0": False}


def parse_settings(pairs: list[str], method: dict) -> dict:
    """Validate ``KEY=VALUE`` pairs against ``method["params"]``; returns typed settings."""
    params = {p["name"]: p for p in method.get("params", [])}
    out = {}
    for pair in pairs:
        key, eq, text = pair.partition("=")
        key = key.strip()
        if not eq or not key:
            raise UsageError(f"bad --set {pair!r}: expected KEY=VALUE")
        if key not in params:
            valid = ", ".join(sorted(params)) or "none"
            raise UsageError(f"unknown parameter {key!r} for method {method['id']}; valid: {valid}")
        out[key] = _coerce(key, text, params[key], method.get("id", ""))
    return out


def _coerce(key: str, text: str, param: dict, method_id: str = ""):
    kind = str(param.get("type", "")).lower()
    if kind == "choice":
        return _choice(key, text, param, method_id)
    value = parse_value(text)
    if "bool" in kind:
        if text.strip().lower() not in _BOOL_WORDS:
            raise UsageError(f"--set {key}: expected true/false, got {text!r}")
        return _BOOL_WORDS[text.strip().lower()]
    if any(k in kind for k in ("int", "u32", "u64", "i32", "i64", "usize")):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or float(value) != int(value):
            raise UsageError(f"--set {key}: expected an integer, got {text!r}")
        value = int(value)
    elif any(k in kind for k in ("float", "f32", "f64")):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value != value:
            raise UsageError(f"--set {key}: expected a number, got {text!r}")
        value = float(value)
    else:
        return text  # a string / enum parameter: the engine validates the choice
    lo, hi = param.get("min"), param.get("max")
    if (lo is not None and value < lo) or (hi is not None and value > hi):
        raise UsageError(f"--set {key}={text}: out of range [{_fmt(lo)}, {_fmt(hi)}]")
    return value


def _choice(key: str, text: str, param: dict, method_id: str = ""):
    """A choice's name; an integer is its index (the engine accepts both: pm's kernel was 0/1/2)."""
    names = list(param.get("choices") or [])
    name = text.strip()
    if name in names:
        return name
    try:
        i = int(name)
    except ValueError:
        i = None
    if i is not None and 0 <= i < len(names):
        return i
    where = f" (method {method_id})" if method_id else ""
    raise UsageError(f"--set {key}={text}{where}: not one of {', '.join(names)}")


def _fmt(v) -> str:
    return "-" if v is None else str(v)


AUTO = {"id": "auto", "name": "chosen from the scene analysis", "built": True, "params": []}


def _find_method(penumbra, method_id: str) -> dict:
    methods = penumbra.methods()
    by_id = {m["id"]: m for m in methods}
    if method_id == "auto":  # settings every built method takes (the common ones)
        built = [m for m in methods if m.get("built")]
        names = set.intersection(*[{p["name"] for p in m.get("params", [])} for m in built]) if built else set()
        return {**AUTO, "params": [p for p in built[0]["params"] if p["name"] in names] if built else []}
    if method_id not in by_id:
        raise UsageError(f"unknown method {method_id!r}; known: {', '.join(by_id)}")
    m = by_id[method_id]
    if not m.get("built", False):
        built = ", ".join(k for k, v in by_id.items() if v.get("built")) or "none"
        raise UsageError(f"method {method_id!r} is not built yet (built: {built})")
    return m


# -- commands -----------------------------------------------------------------


def _load(path: str, frame=None, subdivision_level=None):
    """Read + build the scene; prints warnings; returns (scene, SceneData, seconds)."""
    from .usd import DEFAULT_SUBDIVISION_LEVEL, read_usd

    t0 = time.perf_counter()
    level = DEFAULT_SUBDIVISION_LEVEL if subdivision_level is None else subdivision_level
    try:
        data = read_usd(path, frame, subdivision_level=level)
    except ValueError as e:
        if "subdivision_level" in str(e):
            raise UsageError(str(e).replace("subdivision_level", "--subdivision-level")) from None
        raise
    scene = data.build()
    seconds = time.perf_counter() - t0
    for w in data.warnings:
        print(f"warning: {w}", file=sys.stderr)
    return scene, data, seconds


def cmd_render(args) -> int:
    penumbra = _engine()
    method = _find_method(penumbra, args.method)
    settings = parse_settings(args.set, method)
    size = parse_size(args.size) if args.size else None
    lpes = {}
    for kv in args.lpe:
        name, eq, expr = kv.partition("=")
        if not eq or not name.strip() or not expr.strip():
            raise UsageError(f"--lpe {kv!r}: expected NAME=EXPRESSION, e.g. caustics='C D S+ L'")
        lpes[name.strip()] = expr.strip()
    if not os.path.exists(args.scene):
        raise UsageError(f"scene not found: {args.scene}")
    ref = None
    if args.reference:
        if not os.path.exists(args.reference):
            raise UsageError(f"reference not found: {args.reference}")
        ref = penumbra.read_exr(args.reference)
    outputs = [p for p in (args.output, args.png, args.report) if p]
    if not outputs:
        args.output = os.path.splitext(os.path.basename(args.scene))[0] + ".exr"
        outputs = [args.output]
    for p in outputs:
        os.makedirs(os.path.dirname(os.path.abspath(p)), exist_ok=True)

    scene, data, load_seconds = _load(args.scene, args.frame, args.subdivision_level)
    if size is None:
        size = check_size(*data.resolution) if data.resolution else DEFAULT_SIZE
    if ref is not None and tuple(ref.shape[:2]) != (size[1], size[0]):
        raise UsageError(f"reference {args.reference} is {ref.shape[1]}x{ref.shape[0]}, image is {size[0]}x{size[1]}")

    with _Progress() as progress:
        result = penumbra.render(
            scene,
            args.method,
            spp=args.spp,
            time=args.time,
            target_error=args.target_error,
            light_passes=args.light_passes,
            lpes=lpes,
            size=size,
            seed=args.seed,
            threads=args.threads,
            settings=settings,
            on_progress=progress,
        )
    report = dict(result.report)
    for w in report.get("warnings") or []:
        print(f"warning: {w}", file=sys.stderr)
    seconds = dict(report.get("seconds") or {})
    seconds["load"] = load_seconds
    report["seconds"] = seconds
    if ref is not None and "error" not in report:
        report["error"] = penumbra.error_metrics(result.image, ref)

    if args.output:
        penumbra.write_exr(args.output, result.image, result.aovs)
    if args.png:
        penumbra.write_png(args.png, result.image)
    if args.report:
        with open(args.report, "w") as f:
            json.dump(report, f, indent=2, default=_json_default)
            f.write("\n")
    print(_summary(args.method, size, report, outputs))
    if report.get("cancelled"):
        return 130
    return 0


def _summary(method: str, size, report: dict, outputs) -> str:
    auto = report.get("auto") or {}
    if auto:
        method = f"auto -> {auto['chosen']} ({auto['why']})"
    s = f"{method}: {size[0]}x{size[1]}"
    if report.get("spp") is not None:
        s += f", {report['spp']} spp"
    total = (report.get("seconds") or {}).get("total")
    if total is not None:
        s += f", {total:.2f} s"
    est = report.get("error_estimate") or {}
    if est.get("rel_mse") is not None:
        s += f", est. relMSE {est['rel_mse']:.2g} ({est.get('kind', 'variance')})"
    err = report.get("error") or {}
    if "rel_mse" in err:
        s += f", true relMSE {err['rel_mse']:.4g}"
    if report.get("cancelled"):
        s += " (cancelled)"
    return s + " -> " + ", ".join(outputs)


class _Progress:
    """``on_progress(fraction, info)`` → a tqdm bar on stderr. The first Ctrl-C cancels the
    render (it returns what it has, which is written); a second one interrupts."""

    def __enter__(self):
        import signal
        import threading

        from tqdm import tqdm

        self.bar = tqdm(total=1000, file=sys.stderr, unit="‰", leave=False, disable=None,
                        bar_format="{l_bar}{bar}| {elapsed}<{remaining}{postfix}")
        self.interrupted = False
        self._old = None
        if threading.current_thread() is threading.main_thread():
            self._old = signal.signal(signal.SIGINT, self._on_sigint)
        return self

    def _on_sigint(self, signum, frame):
        if self.interrupted:
            raise KeyboardInterrupt
        self.interrupted = True
        print("\npenumbra: interrupted: finishing with what is rendered (Ctrl-C again to abort)",
              file=sys.stderr)

    def __call__(self, fraction, info=None) -> bool:
        if self.interrupted:
            return False
        try:
            n = int(round(min(max(float(fraction), 0.0), 1.0) * 1000))
            if n > self.bar.n:
                self.bar.update(n - self.bar.n)
            if isinstance(info, dict):
                keys = ["spp"] if "spp" in info else list(info)[:3]
                post = {k: info[k] for k in keys if isinstance(info[k], (int, float, str))}
                if post:
                    self.bar.set_postfix(post, refresh=False)
            return True
        except KeyboardInterrupt:
            return False

    def __exit__(self, *exc):
        import signal

        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)
        self.bar.close()
        return False


def _json_default(o):
    import numpy as np

    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def parse_method_list(text: str, penumbra) -> list[str]:
    ids = [m.strip() for m in text.split(",") if m.strip()]
    if not ids:
        raise UsageError("--methods is empty; give method ids, e.g. --methods pt,bdpt")
    dup = sorted({m for m in ids if ids.count(m) > 1})
    if dup:
        raise UsageError(f"--methods lists {', '.join(dup)} more than once")
    for m in ids:
        _find_method(penumbra, m)
    return ids


def parse_method_settings(pairs: list[str], methods: dict) -> dict:
    """``[METHOD.]KEY=VALUE`` pairs → {method id: typed settings}; ``methods`` maps id → method dict."""
    out = {mid: {} for mid in methods}
    for pair in pairs:
        key, eq, value = pair.partition("=")
        if not eq or not key.strip():
            raise UsageError(f"bad --set {pair!r}: expected [METHOD.]KEY=VALUE")
        prefix, dot, name = key.strip().partition(".")
        if dot:
            if prefix not in methods:
                raise UsageError(f"--set {pair!r}: method {prefix!r} is not in --methods ({', '.join(methods)})")
            out[prefix].update(parse_settings([f"{name}={value}"], methods[prefix]))
            continue
        targets = [mid for mid, m in methods.items() if any(p["name"] == prefix for p in m.get("params", []))]
        if not targets:
            raise UsageError(f"--set {pair!r}: no method in --methods has a parameter {prefix!r}")
        for mid in targets:
            out[mid].update(parse_settings([f"{prefix}={value}"], methods[mid]))
    return out


def _parse_times(text: str) -> list[float]:
    try:
        times = [float(t) for t in text.split(",") if t.strip()]
    except ValueError:
        raise UsageError(f"bad --times {text!r}: expected seconds, e.g. 1,2,4") from None
    if not times or min(times) <= 0 or not all(t == t and t != float("inf") for t in times):
        raise UsageError(f"bad --times {text!r}: every budget must be a number > 0")
    return sorted(times)


def cmd_compare(args) -> int:
    from . import compare as cmp

    penumbra = _engine()
    ids = parse_method_list(args.methods, penumbra)
    by_id = {m["id"]: m for m in penumbra.methods()}
    settings = parse_method_settings(args.set, {mid: by_id[mid] for mid in ids})
    times = _parse_times(args.times) if args.times else cmp.budgets(args.time, args.steps)
    size = parse_size(args.size) if args.size else None
    if not os.path.exists(args.scene):
        raise UsageError(f"scene not found: {args.scene}")
    if args.plot:
        try:
            cmp.require_matplotlib()
        except ImportError as e:
            raise UsageError(str(e)) from None
    ref = None
    if args.output_dir:
        os.makedirs(args.output_dir, exist_ok=True)
        args.json = args.json or os.path.join(args.output_dir, "compare.json")
        args.plot = args.plot or os.path.join(args.output_dir, "plot.png")
        args.save_reference = args.save_reference or (
            None if args.reference else os.path.join(args.output_dir, "reference.exr"))
        try:
            cmp.require_matplotlib()
        except ImportError as e:
            raise UsageError(f"-o DIR writes a plot: {e}") from None
    if args.reference:
        if args.reference_method or args.reference_spp or args.reference_time or (
                args.save_reference and not args.output_dir):
            raise UsageError("give either --reference or --reference-method/--reference-spp/--reference-time "
                             "[--save-reference], not both")
        if not os.path.exists(args.reference):
            raise UsageError(f"reference not found: {args.reference}")
        ref = penumbra.read_exr(args.reference)
        ref_size = (int(ref.shape[1]), int(ref.shape[0]))
        if size is not None and size != ref_size:
            raise UsageError(f"reference {args.reference} is {ref_size[0]}x{ref_size[1]}, --size is {size[0]}x{size[1]}")
        size = ref_size
    else:
        if args.reference_spp and args.reference_time:
            raise UsageError("give --reference-spp or --reference-time, not both")
        ref_method = _find_method(penumbra, args.reference_method or "pt")
        ref_time = None if args.reference_spp else (args.reference_time or 16.0 * max(times))
    for p in (args.plot, args.json, args.save_reference):
        if p:
            os.makedirs(os.path.dirname(os.path.abspath(p)), exist_ok=True)

    scene, data, load_seconds = _load(args.scene, args.frame, args.subdivision_level)
    if size is None:
        size = check_size(*data.resolution) if data.resolution else DEFAULT_SIZE
    reference_info = {"path": args.reference}
    if ref is None:
        ref_seed = args.seed + 1 if args.reference_seed is None else args.reference_seed
        amount = f"{args.reference_spp} spp" if args.reference_spp else f"{ref_time:g} s"
        why = "" if args.reference_method else "no --reference given: "
        print(f"{why}rendering the reference: {ref_method['id']}, {amount}, "
              f"{size[0]}x{size[1]}, seed {ref_seed}", file=sys.stderr)
        with _Progress() as progress:
            ref, rep = cmp.render_reference(scene, ref_method["id"], args.reference_spp, size, ref_seed,
                                            args.threads, on_progress=progress, time=ref_time)
        if rep.get("cancelled"):
            raise KeyboardInterrupt
        reference_info = {"method": ref_method["id"], "spp": rep.get("spp"), "seed": ref_seed,
                          "seconds": (rep.get("seconds") or {}).get("total"), "path": args.save_reference}
        if args.save_reference:
            penumbra.write_exr(args.save_reference, ref, {})

    def on_point(method, p):
        print(f"{method}: budget {p['budget']:g} s -> {p['spp']} spp in {p['seconds']:.3f} s, "
              f"rel_mse {p['rel_mse']:.4g}", file=sys.stderr)

    result = cmp.compare(scene, ids, ref, times, size=size, seed=args.seed, threads=args.threads,
                         settings=settings, on_point=on_point, scene_name=os.path.basename(args.scene))
    result["reference"] = reference_info
    result["load_seconds"] = load_seconds
    print(cmp.format_table(result))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=2, default=_json_default)
            f.write("\n")
    if args.plot:
        cmp.plot(result, args.plot)
    if args.output_dir:
        with open(os.path.join(args.output_dir, "table.md"), "w") as f:
            f.write(cmp.format_table(result) + "\n")
        cmp.write_csv(result, os.path.join(args.output_dir, "points.csv"))
        print(f"wrote {args.output_dir}/table.md, points.csv, compare.json, plot.png", file=sys.stderr)
    return 0


def cmd_info(args) -> int:
    _engine()
    if not os.path.exists(args.scene):
        raise UsageError(f"scene not found: {args.scene}")
    scene, data, seconds = _load(args.scene, args.frame, args.subdivision_level)
    info = {
        "meshes": len(data.meshes),
        "triangles": int(sum(len(m.indices) for m in data.meshes)),
        "instances": len(data.instances),
        "materials": len(data.materials),
        "lights": len(data.lights),
        "camera": data.camera["type"] if data.camera else None,
        "resolution": list(data.resolution) if data.resolution else None,
        "warnings": len(data.warnings),
    }
    try:
        engine_info = scene.info()
    except AttributeError:
        engine_info = {}
    for k, v in dict(engine_info).items():
        info.setdefault(k, v)  # engine extras (its own counts do not override the loader's)
    info["load_seconds"] = round(seconds, 4)
    size = check_size(*data.resolution) if data.resolution else DEFAULT_SIZE
    try:
        info.update(scene.analysis(*size))  # analysis, skipped, auto
    except AttributeError:
        pass
    if args.json:
        print(json.dumps(info, indent=2, default=_json_default))
    else:
        width = max(len(k) for k in info)
        for k, v in info.items():
            if isinstance(v, dict):
                print(f"{k}:")
                for kk, vv in v.items():
                    print(f"  {kk:<{width}}  {vv}")
            elif isinstance(v, list):
                print(f"{k}:" + ("" if v else " -"))
                for vv in v:
                    print(f"  - {vv}")
            else:
                print(f"{k:<{width}}  {'-' if v is None else v}")
    return 0


def cmd_methods(args) -> int:
    methods = _engine().methods()
    if args.json:
        print(json.dumps(methods, indent=2, default=_json_default))
        return 0
    print(format_methods(methods))
    return 0


def format_methods(methods: list[dict]) -> str:
    """A text table: one header line per method, one line per parameter."""
    lines = []
    for m in methods:
        head = f"{m['id']:<6} {'built' if m.get('built') else 'not built':<10} {m.get('name', '')}"
        lines.append(head.rstrip())
        for p in m.get("params", []):
            kind = str(p.get("type", ""))
            num = (lambda v: _fmt(int(v) if v is not None and kind == "int" else v))
            rng = f"[{num(p.get('min'))}, {num(p.get('max'))}]"
            if kind == "choice":  # the names instead of a range
                rng = "{" + "|".join(p.get("choices") or []) + "}"
            default = json.dumps(p.get("default"), default=_json_default)
            lines.append(f"    {p['name']:<14} {kind:<6} default {default:<6} {rng:<14} {p.get('doc', '')}".rstrip())
    return "\n".join(lines)

if __name__ == "__main__":
    sys.exit(main())

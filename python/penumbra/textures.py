"""Image files → linear float32 pixels for the engine's textures (used by the USD loader).

``load_texture(path, colorspace="auto")`` returns a read-only ``float32 [H, W, C]`` array
(C = 1..4), top row first, linear values — what ``Scene.add_texture`` takes. Results are
cached by (absolute path, colour space, modification time).

Formats:

* LDR images (PNG, JPEG, TGA, BMP, TIFF, … — whatever Pillow opens): 8-bit values / 255,
  16-bit / 65535; palette images are expanded to RGB(A); alpha is never colour-converted.
* OpenEXR (``.exr``): ``penumbra.read_exr`` (the engine's exr crate). Alpha is kept only when
  it is not 1 everywhere.
* Radiance RGBE (``.hdr``, ``.pic``): :func:`read_hdr`, the engine's decoder (the image crate) —
  flat and run-length-encoded scanlines, ``EXPOSURE`` undone, ``-Y H +X W`` / ``+Y H +X W``
  orientations. :func:`write_hdr` writes them (for tests and tools).

Colour spaces (UsdUVTexture ``sourceColorSpace``; MaterialX ``colorSpace`` names map to these):

* ``"sRGB"``: the colour channels are decoded with the sRGB curve (IEC 61966-2-1);
* ``"raw"``: values are used as stored;
* ``"auto"`` (UsdUVTexture's rule): the file's own metadata decides — a PNG ``sRGB`` chunk or
  an sRGB ICC profile mean sRGB, a ``gAMA`` of 1.0 or a linear ICC profile mean raw —, and
  without metadata an 8-bit image of 3 or 4 channels is sRGB and anything else (greyscale,
  16-bit, float) raw.

Float formats (EXR, HDR) are linear whatever is asked for. Errors raise ``FileNotFoundError``
(missing file) or :class:`TextureError` (unreadable / corrupt), both naming the file.
"""

from __future__ import annotations

import os
import re
import threading
from typing import Callable, Optional

import numpy as np

__all__ = [
    "TextureError",
    "load_texture",
    "read_hdr",
    "write_hdr",
    "srgb_to_linear",
    "linear_to_srgb",
    "normalize_colorspace",
    "clear_cache",
]

FLOAT_EXTENSIONS = (".exr", ".hdr", ".pic", ".rgbe")

_cache: dict = {}
_lock = threading.Lock()


class TextureError(ValueError):
    """An image file that cannot be decoded (the message names the file)."""


def srgb_to_linear(v: np.ndarray) -> np.ndarray:
    """The sRGB decoding curve (IEC 61966-2-1), elementwise, for values in [0, 1]."""
    v = np.asarray(v, dtype=np.float32)
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4).astype(np.float32)


def linear_to_srgb(v: np.ndarray) -> np.ndarray:
    """The sRGB encoding curve (inverse of :func:`srgb_to_linear`), values clipped to [0, 1]."""
    v = np.clip(np.asarray(v, dtype=np.float32), 0.0, 1.0)
    return np.where(v <= 0.0031308, v * 12.92, 1.055 * v ** (1.0 / 2.4) - 0.055).astype(np.float32)


_SRGB_NAMES = {"srgb", "srgb_texture", "g22_rec709", "srgb_rec709", "srgb_displayp3", "srgb - texture",
               "utility - srgb - texture"}
_RAW_NAMES = {"raw", "linear", "lin_rec709", "lin_srgb", "srgb_linear", "lin_rec709_scene", "scene_linear",
              "data", "non-color", "utility - raw", "linear rec.709 (srgb)", "acescg", "lin_ap1", "lin_ap0",
              "aces2065-1", "lin_displayp3", "lin_rec2020"}


def normalize_colorspace(name: Optional[str]) -> tuple[str, Optional[str]]:
    """``(space, note)``: a UsdUVTexture / MaterialX / OCIO colour-space name as ``"auto"``,
    ``"sRGB"`` or ``"raw"``; ``note`` says what was approximated (None when exact)."""
    if name is None or str(name).strip() == "" or str(name).lower() == "auto":
        return "auto", None
    n = str(name).strip().lower()
    if n in _SRGB_NAMES:
        return "sRGB", None
    if n in _RAW_NAMES:
        note = None
        if n in ("acescg", "lin_ap1", "lin_ap0", "aces2065-1", "lin_displayp3", "lin_rec2020"):
            note = f"colour space {name!r} read as linear Rec.709 (no gamut conversion)"
        return "raw", note
    return "raw", f"unknown colour space {name!r} read as raw (linear)"


def clear_cache():
    """Forget every cached image."""
    with _lock:
        _cache.clear()


def load_texture(path, colorspace: str = "auto", warn: Optional[Callable[[str], None]] = None) -> np.ndarray:
    """Decode the image at ``path`` into linear ``float32 [H, W, C]`` (read-only, cached).

    ``colorspace``: ``"auto"``, ``"sRGB"`` or ``"raw"`` (see the module doc; other names go
    through :func:`normalize_colorspace`). ``warn`` receives notes such as "sRGB asked for a
    float image; used as linear". Raises ``FileNotFoundError`` / :class:`TextureError`.
    """
    path = os.fspath(path)
    space, note = normalize_colorspace(colorspace)
    if note and warn:
        warn(f"{path}: {note}")
    full = os.path.abspath(path)
    if not os.path.isfile(full):
        raise FileNotFoundError(f"texture file not found: {path}")
    try:
        mtime = os.stat(full).st_mtime_ns
    except OSError as e:
        raise TextureError(f"cannot read texture {path}: {e}") from None
    key = (full, space, mtime)
    with _lock:
        hit = _cache.get(key)
    if hit is not None:
        return hit
    ext = os.path.splitext(full)[1].lower()
    if ext in FLOAT_EXTENSIONS:
        pixels = _read_float(full, path, ext)
        if space == "sRGB" and warn:
            warn(f"{path}: sourceColorSpace sRGB on a floating-point image; used as linear")
    else:
        pixels = _read_ldr(full, path, space)
    pixels = np.ascontiguousarray(pixels, dtype=np.float32)
    if not np.isfinite(pixels).all():
        bad = int((~np.isfinite(pixels)).sum())
        if warn:
            warn(f"{path}: {bad} NaN/Inf values replaced by 0")
        pixels = np.nan_to_num(pixels, nan=0.0, posinf=0.0, neginf=0.0)
    if (pixels < 0).any():
        if warn:
            warn(f"{path}: negative values clamped to 0")
        pixels = np.maximum(pixels, 0.0)
    pixels.setflags(write=False)
    with _lock:
        _cache[key] = pixels
    return pixels


# -- LDR (Pillow) -----------------------------------------------------------------


def _read_ldr(full: str, shown: str, space: str) -> np.ndarray:
    try:
        from PIL import Image
    except ImportError:  # pragma: no cover - Pillow is a dependency of the project
        raise TextureError(f"cannot read texture {shown}: Pillow is not installed") from None
    try:
        with Image.open(full) as im:
            im.load()
            info = dict(im.info)
            mode = im.mode
            if mode == "P" or mode == "PA":
                im = im.convert("RGBA" if ("transparency" in info or mode == "PA") else "RGB")
            elif mode in ("1", "CMYK", "YCbCr", "LAB", "HSV"):
                im = im.convert("RGB" if mode != "1" else "L")
            mode = im.mode
            a = np.asarray(im)
    except (OSError, SyntaxError, ValueError) as e:
        raise TextureError(f"cannot decode texture {shown}: {e}") from None
    except Exception as e:  # Pillow raises a few odd types on truncated files
        raise TextureError(f"cannot decode texture {shown}: {type(e).__name__}: {e}") from None
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3 or a.shape[2] > 4 or a.size == 0:
        raise TextureError(f"cannot use texture {shown}: unexpected pixel layout {a.shape} (mode {mode})")
    if a.dtype == np.uint8:
        bits = 8
        f = a.astype(np.float32) / 255.0
    elif a.dtype in (np.uint16, np.dtype(">u2"), np.dtype("<u2")) or mode.startswith("I;16"):
        bits = 16
        f = a.astype(np.float32) / 65535.0
    elif a.dtype == np.int32:  # mode "I": 16-bit PNGs often arrive like this
        bits = 16 if a.max(initial=0) <= 65535 else 32
        f = a.astype(np.float32) / (65535.0 if bits == 16 else float(a.max()))
    elif a.dtype == bool:
        bits = 1
        f = a.astype(np.float32)
    else:  # mode "F": float
        bits = 32
        f = a.astype(np.float32)
    channels = f.shape[2]
    if space == "auto":
        space = _auto_space(info, bits, channels)
    if space == "sRGB":
        colour = 3 if channels >= 3 else 1
        f[:, :, :colour] = srgb_to_linear(f[:, :, :colour])
    return f


def _auto_space(info: dict, bits: int, channels: int) -> str:
    """UsdUVTexture's ``auto``: the file's metadata, else sRGB for 8-bit RGB(A)."""
    if "srgb" in info:  # PNG sRGB chunk
        return "sRGB"
    icc = info.get("icc_profile")
    if icc:
        desc = _icc_description(icc).lower()
        if "linear" in desc or "lin_" in desc or "scene-referred" in desc:
            return "raw"
        if "srgb" in desc or "iec61966" in desc or "display p3" in desc:
            return "sRGB"
    gamma = info.get("gamma")
    if gamma:
        try:
            g = float(gamma)
        except (TypeError, ValueError):
            g = 0.0
        if abs(g - 1.0) < 0.02:
            return "raw"
        if abs(g - 1 / 2.2) < 0.02:
            return "sRGB"
    return "sRGB" if bits == 8 and channels in (3, 4) else "raw"


def _icc_description(icc: bytes) -> str:
    """The profile description of an ICC profile, best effort (ASCII scraping of 'desc')."""
    try:
        i = icc.find(b"desc")
        chunk = icc[i:i + 200] if i >= 0 else icc[:200]
        text = re.sub(rb"[^\x20-\x7e]", b"", chunk).decode("ascii", "ignore")
        return text
    except Exception:
        return ""


# -- EXR and Radiance HDR: the engine's decoders ---------------------------------------


def _read_float(full: str, shown: str, ext: str) -> np.ndarray:
    from . import _core

    try:
        px = np.asarray(_core.read_exr(full) if ext == ".exr" else _core.read_hdr(full), dtype=np.float32)
    except FileNotFoundError:
        raise FileNotFoundError(f"texture file not found: {shown}") from None
    except Exception as e:
        raise TextureError(f"cannot decode texture {shown}: {_one_line(e)}") from None
    if px.ndim != 3 or px.shape[2] not in (3, 4) or px.size == 0:
        raise TextureError(f"cannot use texture {shown}: unexpected pixel layout {px.shape}")
    return px[:, :, :3] if px.shape[2] == 4 and (px[:, :, 3] == 1.0).all() else px


def _one_line(e: Exception) -> str:
    s = str(e).strip().splitlines()
    return s[0] if s else type(e).__name__


def read_hdr(data: bytes) -> np.ndarray:
    """Decode a Radiance RGBE image (the bytes of a ``.hdr`` file, or its path) into
    ``float32 [H, W, 3]``, top row first, ``EXPOSURE`` undone. Raises ``ValueError`` on
    malformed input."""
    from . import _core

    return _core.read_hdr(bytes(data) if isinstance(data, (bytearray, memoryview)) else data)


def write_hdr(path, image: np.ndarray, rle: bool = True):
    """Write ``float [H, W, 3]`` (top row first) as a Radiance RGBE file (for tests and tools)."""
    img = np.asarray(image, dtype=np.float32)
    if img.ndim != 3 or img.shape[2] < 3:
        raise ValueError(f"write_hdr {path}: image must be [H, W, 3], got {img.shape}")
    img = np.maximum(img[:, :, :3], 0.0)
    h, w = img.shape[:2]
    m = img.max(axis=2)
    mant, ex = np.frexp(m)
    scale = np.where(m > 1e-32, mant * 256.0 / np.where(m > 0, m, 1.0), 0.0)
    rgbe = np.zeros((h, w, 4), dtype=np.uint8)
    rgbe[..., :3] = np.clip(img * scale[..., None], 0, 255).astype(np.uint8)
    rgbe[..., 3] = np.where(m > 1e-32, ex + 128, 0).astype(np.uint8)
    parts = [b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n", f"-Y {h} +X {w}\n".encode()]
    if rle and 8 <= w <= 0x7FFF:
        for y in range(h):
            parts.append(bytes([2, 2, w >> 8, w & 0xFF]))
            for c in range(4):
                parts.append(_rle_channel(rgbe[y, :, c]))
    else:
        parts.append(rgbe.tobytes())
    with open(path, "wb") as f:
        f.write(b"".join(parts))


def _rle_channel(v: np.ndarray) -> bytes:
    out = bytearray()
    i, n = 0, len(v)
    while i < n:
        j = i
        while j < n and j - i < 127 and v[j] == v[i]:
            j += 1
        if j - i >= 3:
            out += bytes([128 + (j - i), int(v[i])])
            i = j
            continue
        j = i
        while j < n and j - i < 128 and not (j + 2 < n and v[j] == v[j + 1] == v[j + 2]):
            j += 1
        out += bytes([j - i]) + bytes(v[i:j].tolist())
        i = j
    return bytes(out)

"""What Blender leaves: the engine's memory budget (``max_memory``) inside Blender.

The engine's default budget is 75 % of physical memory, which counts the memory Blender
itself holds (its scene, undo, images) as free. Inside Blender a budget of 0 in the panel
therefore becomes 75 % of what the system still has available when the render starts:
``MemAvailable`` on Linux, free + inactive + speculative pages on macOS (``vm_stat``, or
``vm.page_free_count`` through ``sysctlbyname`` when it cannot run), ``ullAvailPhys`` of
``GlobalMemoryStatusEx`` on Windows. Where no figure can be read the engine's default stays.
"""

import ctypes
import re
import subprocess
import sys

SHARE = 0.75


def _linux():
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


def _vm_stat() -> str:
    return subprocess.run(["vm_stat"], capture_output=True, text=True, timeout=5, check=True).stdout


def _sysctl(name: str):
    """An integer ``sysctlbyname`` value (macOS), or None."""
    try:
        libc = ctypes.CDLL("libc.dylib" if sys.platform == "darwin" else None, use_errno=True)
        val = ctypes.c_uint64(0)
        size = ctypes.c_size_t(ctypes.sizeof(val))
        if libc.sysctlbyname(name.encode(), ctypes.byref(val), ctypes.byref(size), None, ctypes.c_size_t(0)):
            return None
        return int(val.value) if size.value == 8 else int(val.value & 0xFFFFFFFF)
    except (OSError, AttributeError):
        return None


def _macos():
    try:
        out = _vm_stat()
        page = int(re.search(r"page size of (\d+) bytes", out).group(1))
        pages = {m.group(1): int(m.group(2)) for m in re.finditer(r"Pages ([\w ]+?):\s+(\d+)", out)}
        n = sum(pages.get(k, 0) for k in ("free", "inactive", "speculative"))
        if n > 0:
            return n * page
    except (OSError, ValueError, AttributeError, subprocess.SubprocessError):
        pass
    free, page = _sysctl("vm.page_free_count"), _sysctl("hw.pagesize")
    return free * page if free and page else None


class _MemoryStatusEx(ctypes.Structure):
    _fields_ = [("dwLength", ctypes.c_uint32), ("dwMemoryLoad", ctypes.c_uint32),
                ("ullTotalPhys", ctypes.c_uint64), ("ullAvailPhys", ctypes.c_uint64),
                ("ullTotalPageFile", ctypes.c_uint64), ("ullAvailPageFile", ctypes.c_uint64),
                ("ullTotalVirtual", ctypes.c_uint64), ("ullAvailVirtual", ctypes.c_uint64),
                ("ullAvailExtendedVirtual", ctypes.c_uint64)]


def _kernel32():
    return ctypes.windll.kernel32  # only on Windows


def _windows():
    try:
        stat = _MemoryStatusEx()
        stat.dwLength = ctypes.sizeof(_MemoryStatusEx)
        if not _kernel32().GlobalMemoryStatusEx(ctypes.byref(stat)):
            return None
        return int(stat.ullAvailPhys) or None
    except (OSError, AttributeError):
        return None


def available_bytes():
    """Bytes the system can still give (see the module doc), or None."""
    if sys.platform.startswith("linux"):
        return _linux()
    if sys.platform == "darwin":
        return _macos()
    if sys.platform == "win32":
        return _windows()
    return None


def with_budget(settings: dict) -> dict:
    """``settings`` with ``max_memory`` set from what Blender leaves when the panel says 0."""
    if settings.get("max_memory", 0) != 0:
        return settings
    avail = available_bytes()
    if not avail:
        return settings
    return dict(settings, max_memory=int(SHARE * avail))

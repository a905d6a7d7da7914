"""What Blender leaves: the engine's memory budget (``max_memory``) inside Blender.

The engine's default budget is 75 % of physical memory, which counts the memory Blender
itself holds (its scene, undo, images) as free. Inside Blender a budget of 0 in the panel
therefore becomes 75 % of what the system still has available (``MemAvailable``) when the
render starts. Where that figure cannot be read (not Linux) the engine's default stays.
"""

SHARE = 0.75


def available_bytes():
    """Bytes the system can still give (Linux ``/proc/meminfo`` MemAvailable), or None."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


def with_budget(settings: dict) -> dict:
    """``settings`` with ``max_memory`` set from what Blender leaves when the panel says 0."""
    if settings.get("max_memory", 0) != 0:
        return settings
    avail = available_bytes()
    if not avail:
        return settings
    return dict(settings, max_memory=int(SHARE * avail))

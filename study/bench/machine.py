"""What a benchmark ran on, reported with every result."""

from __future__ import annotations

import os
import platform


def machine() -> dict[str, object]:
    """What the numbers were measured on."""
    return {
        "cpus": os.cpu_count(),
        "machine": platform.machine(),
        "python": platform.python_version(),
    }

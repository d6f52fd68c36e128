"""The CPU the benchmarks ran on, for the one line each of them prints about its machine."""

from __future__ import annotations

import os
import platform


def cpu_name() -> str:
    """Return the CPU's model name and core count, e.g. "Intel(R) Xeon(R) Processor, 2 cores"."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as info:
            names = [line.split(":", 1)[1].strip() for line in info if "model name" in line]
        cpu = names[0] if names else cpu
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores"

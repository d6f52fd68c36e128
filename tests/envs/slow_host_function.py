"""A host function for the worker tests: it answers after a while (`slow_host_function:Slow`)."""

from __future__ import annotations

import time

import numpy as np


class Slow:
    """Return the rows unchanged after half a second."""

    def __call__(self, rows: np.ndarray) -> tuple[np.ndarray]:
        time.sleep(0.5)
        return (rows,)

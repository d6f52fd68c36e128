"""Narrow silencers of what other libraries print as they load or connect, one message each.

Everything else those libraries write still gets through; nothing is patched or left changed.
"""

from __future__ import annotations

import functools
import importlib
import importlib.util
import os
import re
import sys
import tempfile
import threading
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TextIO

from perlin_rl.extras import installed_version

GLFW_NO_DISPLAY = r".*The DISPLAY environment variable is missing"
"""glfw's warning when dm_control tries its default GLFW renderer on a machine without X."""

BULLET_LINES = (re.compile(r"^pybullet build time: .*$"), re.compile(r"^argv\[0\]=$"))
"""The lines pybullet's C library prints when it is imported and when a client connects."""


class _DroppingStream:
    """A text stream that forwards every write but exact repeats of `texts` (and their newline).

    `print(text, file=sys.stderr)` writes `text`, then the line end separately, so the write
    right after a dropped text is dropped too when it is exactly a newline.
    """

    def __init__(self, target: TextIO, texts: frozenset[str]) -> None:
        self._target = target
        self._texts = texts
        self._after_drop = False

    def write(self, text: str) -> int:
        dropped = text in self._texts or (self._after_drop and text == "\n")
        self._after_drop = text in self._texts
        if not dropped:
            self._target.write(text)
        return len(text)

    def flush(self) -> None:
        self._target.flush()

    def __getattr__(self, name: str) -> object:
        return getattr(self._target, name)


@functools.cache
def _import_notices() -> frozenset[str]:
    """Return the notices that gym and gymnasium-robotics print at import, from their sources."""
    texts: set[str] = set()
    gym = installed_version("gym")
    if importlib.util.find_spec("gym_notices") is not None and gym is not None:
        from gym_notices.notices import notices

        texts.add(notices.get(gym, ""))
    robotics_version = installed_version("gymnasium_robotics")
    if importlib.util.find_spec("farama_notifications") and robotics_version is not None:
        from farama_notifications import notifications

        robotics = notifications.get("gymnasium_robotics", {})
        texts.add(robotics.get(robotics_version, ""))
    return frozenset(texts - {""})


@contextmanager
def import_notices_dropped() -> Iterator[None]:
    """Drop gym's "unmaintained" banner and gymnasium-robotics' Adroit notice from stderr.

    Both print once, when their package is first imported: gym 0.26 (installed for pybullet)
    when SB3 imports it, gymnasium-robotics when the mazes import it. Neither concerns a user
    of this package, and a bad-input error must stay one line. Use it around those imports.
    """
    texts = _import_notices()
    if not texts:
        yield
        return
    stream = sys.stderr
    sys.stderr = _DroppingStream(stream, texts)  # type: ignore[assignment]
    try:
        yield
    finally:
        sys.stderr = stream


def import_gym_quietly() -> None:
    """Import the old gym now, if it is installed, without its "unmaintained" banner.

    Stable-Baselines3 imports gym whenever it is installed (pybullet needs it), and gym prints
    the banner on its first import; once imported here, SB3's import of it prints nothing.
    Call it before anything imports SB3.
    """
    if "gym" not in sys.modules and importlib.util.find_spec("gym") is not None:
        with import_notices_dropped():
            importlib.import_module("gym")


@contextmanager
def glfw_display_error_ignored() -> Iterator[None]:
    """Ignore glfw's "DISPLAY environment variable is missing" warning, and only that one.

    dm_control tries its GLFW renderer first when `MUJOCO_GL` is unset; without X, glfw warns,
    and dm_control falls back to another renderer (training renders nothing anyway).
    """
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=GLFW_NO_DISPLAY, module="glfw")
        yield


@contextmanager
def bullet_lines_dropped() -> Iterator[None]:
    """Drop the lines of :data:`BULLET_LINES` that pybullet's C code prints to stdout / stderr.

    C code writes to the file descriptors, past `sys.stdout`; both are captured to a temporary
    file while the block runs and every other line is written back in order afterwards.
    """
    with _fd_lines_dropped(1, sys.stdout), _fd_lines_dropped(2, sys.stderr):
        yield


@contextmanager
def _fd_lines_dropped(fd: int, stream: TextIO) -> Iterator[None]:
    stream.flush()
    saved = os.dup(fd)
    with tempfile.TemporaryFile() as capture:
        os.dup2(capture.fileno(), fd)
        try:
            yield
        finally:
            stream.flush()
            os.dup2(saved, fd)
            os.close(saved)
            capture.seek(0)
            lines = capture.read().splitlines(keepends=True)
            os.write(fd, b"".join(line for line in lines if not _is_bullet_line(line)))


def _is_bullet_line(line: bytes) -> bool:
    text = line.decode(errors="replace").rstrip("\r\n")
    return any(pattern.match(text) for pattern in BULLET_LINES)


@contextmanager
def tensorboard_thread_errors_deferred() -> Iterator[None]:
    """Print no traceback when TensorBoard's writer thread fails (a full disk): the run raises it.

    The thread keeps its exception and re-raises it in the thread that writes or closes next,
    so the run fails with it (a worker's failed run, one line); its own traceback on stderr
    would say the same thing twice. Any other thread's exception is printed as before.
    """
    previous = threading.excepthook

    def hook(args: threading.ExceptHookArgs) -> None:
        thread = args.thread
        writer = type(thread).__module__.startswith("tensorboard.") if thread else False
        if not (writer and getattr(thread, "exception", None) is args.exc_value):
            previous(args)

    threading.excepthook = hook
    try:
        yield
    finally:
        threading.excepthook = previous

"""The output dir of a sweep or a run: checked before anything is created.

A command refused before its first run puts the dir back as it found it.
"""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


def check_output_dir(out: str | Path) -> Path:
    """Check, creating nothing, that an output dir can be one: not empty, not a file.

    :param out: the directory: new, or the output dir of an earlier sweep or run
    :return: it as a Path
    :raises ValueError: if it is empty or names a file (or lies under one)
    """
    if not str(out).strip():
        raise ValueError(
            "--out is empty; give a directory (a new one, or the output dir of an earlier sweep)"
        )
    out = Path(out)
    for path in (out, *out.parents):
        if path.exists() and not path.is_dir():
            what = "is a file" if path == out else f"lies under the file {str(path)!r}"
            raise ValueError(
                f"output dir {str(out)!r} {what}; give a directory (a new one, or the output "
                "dir of an earlier sweep)"
            )
    return out


def output_dir(out: str | Path) -> Path:
    """Create an output dir (and its parents) if needed.

    :param out: the directory: new, or the output dir of an earlier sweep or run
    :return: it as a Path
    :raises ValueError: if it names a file, or cannot be created
    """
    out = check_output_dir(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise ValueError(f"cannot create output dir {str(out)!r}: {error.strerror}") from None
    return out


class Undo:
    """What `left_as_found` yields: `keep()` once the first run starts, so the dir stays."""

    def __init__(self) -> None:
        self.kept = False

    def keep(self) -> None:
        """Keep what the block made from now on, whatever it raises later."""
        self.kept = True


@contextmanager
def left_as_found(out: str | Path) -> Iterator[Undo]:
    """Remove what the block adds to an output dir (the dir itself if new) when it raises.

    Wraps the steps before a sweep's first run (creating the dir, locking it, opening and
    planning the store) and ends with `keep()`, so that a refused command leaves the dir as
    it found it. Entries that were there before are kept untouched.

    :param out: the output dir, existing or not
    """
    out = Path(out)
    missing = [path for path in (out, *out.parents) if not path.exists()]
    before = set(out.iterdir()) if out.is_dir() else set()
    undo = Undo()
    try:
        yield undo
    except BaseException:
        if undo.kept:
            raise
        if out.is_dir():
            for entry in set(out.iterdir()) - before:
                if entry.is_dir() and not entry.is_symlink():
                    shutil.rmtree(entry, ignore_errors=True)
                else:
                    entry.unlink(missing_ok=True)
        for path in missing:
            # Only the dirs this block created, and only if nothing else was put in them.
            if path.is_dir() and not any(path.iterdir()):
                path.rmdir()
        raise

"""perlin-rl: smooth, structured exploration for continuous-control reinforcement learning.

Perlin noise as a drop-in replacement for the white noise of Gaussian policies, every baseline
noise, the paper's environments and a sweep runner that reproduces its figures.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("perlin-rl")
    """The installed distribution's version (pyproject.toml's), "0+unknown" if not installed."""
except PackageNotFoundError:
    # A source tree on sys.path without an install (`pip install -e .` gives the metadata).
    __version__ = "0+unknown"

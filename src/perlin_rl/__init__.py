"""perlin-rl: smooth, structured exploration for continuous-control reinforcement learning.

Perlin noise as a drop-in replacement for the white noise of Gaussian policies, every baseline
noise, the paper's environments and a sweep runner that reproduces its figures.
`perlin_rl.__version__` is the installed distribution's version, read from its metadata.
"""


def __getattr__(name: str) -> str:
    # Read on first use: importlib.metadata costs about 0.1 s, half of `import perlin_rl.noise`.
    if name == "__version__":
        from importlib.metadata import PackageNotFoundError, version

        try:
            return version("perlin-rl")
        except PackageNotFoundError:
            # A source tree on sys.path without an install (`pip install -e .` gives metadata).
            return "0+unknown"
    raise AttributeError(f"module 'perlin_rl' has no attribute {name!r}")

"""perlin-rl: smooth, structured exploration for continuous-control reinforcement learning.

Perlin noise as a drop-in replacement for the white noise of Gaussian policies, every baseline
noise, the paper's environments and a sweep runner that reproduces its figures.
"""

__version__ = "0.1.0"

"""The paper's noise-only figures: no training, only the noise core, the metrics and matplotlib.

`noise_demo` draws figures 5 and 2 and the noises' statistics table (`perlin-rl noise-demo`),
`box_figure` figure 1's exploration box, `noise_spectra` the noises' spectra. It needs the
`figures` extra: `pip install "perlin-rl[figures]"` (matplotlib; gymnasium for the box).
"""

"""Where each noise puts its power: the spectrum over one episode and the spread of its running sum.

The running sum is the path of a point whose velocity is the noise, like the Point maze agent.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from perlin_rl.extras import extra_needed
from perlin_rl.noise import make_noise
from perlin_rl.noise.colored import PUBLISHED_SEQ_LEN
from perlin_rl.noise.perlin_process import DEFAULT_K_SPEED

EPISODE_STEPS = 1000
N_STREAMS = 1024
# Frequency bands in cycles per step; the first holds only f = 0 (the episode's mean).
BANDS = ((0.0, 0.0), (0.001, 0.01), (0.01, 0.05), (0.05, 0.2), (0.2, 0.5))
MSD_LAGS = (1, 10, 100, 1000)
# Without lines="shared": it only couples envs (env e is env 0 20 columns later), which the
# per-episode statistics of one line do not see, and would make the episodes dependent.
PUBLISHED_PERLIN = {"field": "perlin-noise", "normalize": "constant", "restart": "never"}
PUBLISHED_COLORED = {"seq_len": PUBLISHED_SEQ_LEN, "restart": "never", "variance": "colorednoise"}


@dataclass(frozen=True)
class SpectrumArm:
    """One noise of the comparison.

    :param label: the row label
    :param kind: a kind of `perlin_rl.noise.NOISE_KINDS`
    :param params: its keyword arguments
    """

    label: str
    kind: str
    params: dict[str, Any] = field(default_factory=dict)


SPECTRUM_ARMS = (
    SpectrumArm("white", "white"),
    SpectrumArm("perlin k0.05", "perlin", {"k_speed": 0.05}),
    SpectrumArm("perlin k0.1", "perlin", {"k_speed": 0.1}),
    SpectrumArm(f"perlin k{DEFAULT_K_SPEED:g}", "perlin"),
    SpectrumArm(f"perlin k{DEFAULT_K_SPEED:g} published", "perlin", PUBLISHED_PERLIN),
    SpectrumArm("pink", "pink"),
    SpectrumArm("pink published", "pink", PUBLISHED_COLORED),
    SpectrumArm("halfbeta", "halfbeta"),
    SpectrumArm("halfbeta published", "halfbeta", PUBLISHED_COLORED),
)
"""Perlin at three speeds, white, pink and HalfBeta, and the published code's variants."""


@dataclass(frozen=True)
class NoiseSpectrum:
    """The measured spectrum and running-sum spread of one noise over one episode.

    :param label: the arm's label
    :param freqs: the frequencies of the periodogram, cycles per step
    :param power: the mean periodogram |FFT|^2 / steps (the mean square is its average)
    :param msd: mean squared displacement E[X_t^2] of X_t = eps_1 + ... + eps_t, t = 1..steps
    :param variance: the mean square E[eps^2]
    """

    label: str
    freqs: np.ndarray
    power: np.ndarray
    msd: np.ndarray
    variance: float

    def band_shares(self) -> list[float]:
        """Return the share of the episode's power in each of `BANDS` (they sum to 1).

        :return: one share per band
        """
        total = self.power.sum()
        shares = []
        for low, high in BANDS:
            band = (self.freqs == 0) if high == 0 else (self.freqs > low) & (self.freqs <= high)
            shares.append(float(self.power[band].sum() / total))
        return shares


def episode_noise(arm: SpectrumArm, steps: int, n_streams: int, seed: int) -> np.ndarray:
    """Draw `n_streams` independent episodes of `steps` steps of the arm's noise.

    :param arm: the noise
    :param steps: the episode length
    :param n_streams: the number of streams (envs of one process, one dimension each)
    :param seed: the seed of the process
    :return: float64 array (steps, n_streams)
    """
    proc = make_noise(arm.kind, (n_streams, 1), seed=seed, **arm.params)
    return np.stack([proc.sample()[:, 0].astype(np.float64) for _ in range(steps)])


def measure(
    arm: SpectrumArm, steps: int = EPISODE_STEPS, n_streams: int = N_STREAMS, seed: int = 0
) -> NoiseSpectrum:
    """Measure the arm's periodogram and the MSD of its running sum over one episode.

    The periodogram keeps the episode's mean (f = 0): a noise whose episode mean is far from
    0 pushes the point one way all episode, which is drift, not exploration of both sides.

    :param arm: the noise
    :param steps: the episode length
    :param n_streams: the number of independent episodes averaged
    :param seed: the seed of the noise
    :return: the measured spectrum
    """
    x = episode_noise(arm, steps, n_streams, seed)
    power = (np.abs(np.fft.rfft(x, axis=0)) ** 2 / steps).mean(axis=1)
    msd = (np.cumsum(x, axis=0) ** 2).mean(axis=1)
    return NoiseSpectrum(arm.label, np.fft.rfftfreq(steps), power, msd, float(np.mean(x**2)))


def spectra_table(spectra: list[NoiseSpectrum]) -> str:
    """Return the Markdown tables of band shares and running-sum MSD.

    :param spectra: the measured noises
    :return: two Markdown tables
    """

    def band_name(low: float, high: float) -> str:
        if high == 0:
            return "f = 0 (mean)"
        return f"{1 / high:g}-{1 / low:g} steps"

    head = "| noise | E[eps^2] | " + " | ".join(band_name(*b) for b in BANDS) + " |"
    lines = ["Share of one episode's power by period:", "", head, "|" + " --- |" * (len(BANDS) + 2)]
    for s in spectra:
        shares = " | ".join(f"{share:.1%}" for share in s.band_shares())
        lines.append(f"| {s.label} | {s.variance:.2f} | {shares} |")
    lag_head = " | ".join(f"t = {t}" for t in MSD_LAGS)
    lines += [
        "",
        "Mean squared displacement E[X_t^2] of the running sum (white: t):",
        "",
        f"| noise | {lag_head} | slope 10-100 | slope 100-1000 |",
        "|" + " --- |" * (len(MSD_LAGS) + 3),
    ]
    for s in spectra:
        values = " | ".join(f"{s.msd[t - 1]:.3g}" for t in MSD_LAGS)
        slopes = [np.log10(s.msd[b - 1] / s.msd[a - 1]) for a, b in ((10, 100), (100, 1000))]
        lines.append(f"| {s.label} | {values} | {slopes[0]:.2f} | {slopes[1]:.2f} |")
    return "\n".join(lines) + "\n"


def write_noise_spectra(
    out_dir: str | Path, steps: int = EPISODE_STEPS, n_streams: int = N_STREAMS, seed: int = 0
) -> list[NoiseSpectrum]:
    """Write `noise_spectra.png` (spectrum and MSD panels) and `table.md` into `out_dir`.

    :param out_dir: the folder to write (created)
    :param steps: the episode length
    :param n_streams: the number of independent episodes per noise
    :param seed: the seed of every noise
    :return: the measured spectra, in `SPECTRUM_ARMS` order
    """
    with extra_needed("perlin_rl.figures", "figures"):
        import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    spectra = [measure(arm, steps, n_streams, seed) for arm in SPECTRUM_ARMS]
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "table.md").write_text(spectra_table(spectra))
    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 4.6))
    edges = np.geomspace(1 / steps, 0.5, 25)
    t = np.arange(1, steps + 1)
    for s in spectra:
        style = "--" if "published" in s.label else "-"
        # Log-spaced bins, so every decade of frequency gets the same number of points.
        which = np.digitize(s.freqs[1:], edges)
        binned = [s.power[1:][which == i].mean() for i in np.unique(which)]
        centres = [s.freqs[1:][which == i].mean() for i in np.unique(which)]
        (line,) = left.loglog(centres, binned, style, label=s.label)
        left.plot(s.freqs[1] / 2, s.power[0], "o", color=line.get_color(), ms=4)
        right.loglog(t, s.msd, style, color=line.get_color(), label=s.label)
    right.loglog(t, t, ":", color="grey", label="t (white)")
    left.set(
        xlabel="frequency (cycles per step); dots at the left: f = 0",
        ylabel="power (mean periodogram)",
        title=f"Power spectrum over {steps} steps",
    )
    right.set(
        xlabel="steps t", ylabel="E[X_t^2]", title="Mean squared displacement of the running sum"
    )
    left.legend(fontsize=7)
    right.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "noise_spectra.png", dpi=110)
    plt.close(fig)
    return spectra

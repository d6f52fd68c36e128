"""The spectrum and running-sum MSD table: white's known values, shares, files, reproducibility."""

import numpy as np

from perlin_rl.figures.noise_spectra import (
    BANDS,
    SPECTRUM_ARMS,
    SpectrumArm,
    measure,
    spectra_table,
    write_noise_spectra,
)


def test_white_noise_has_a_flat_spectrum_and_msd_t():
    # 400 episodes of 200 steps: E[X_t^2] = t, and the estimate's relative sd is
    # sqrt(2 / 400) = 0.071 at every t, so a bound of 0.3 is > 4 sd.
    white = measure(SpectrumArm("white", "white"), steps=200, n_streams=400, seed=0)
    t = np.arange(1, 201)
    assert np.all(np.abs(white.msd / t - 1) < 0.3)
    # A flat spectrum: about 1 at every frequency (each bin's mean has sd 1 / sqrt(400)).
    assert abs(white.power.mean() - 1) < 0.05
    shares = white.band_shares()
    assert len(shares) == len(BANDS) and abs(sum(shares) - 1) < 1e-9


def test_slow_perlin_puts_its_power_at_long_periods_and_spreads_further():
    fast = measure(SpectrumArm("k0.33", "perlin"), steps=200, n_streams=64, seed=1)
    slow = measure(SpectrumArm("k0.05", "perlin", {"k_speed": 0.05}), steps=200, n_streams=64)
    # Power in periods of 20-100 steps: most of k0.05's, under a fifth of k0.33's.
    assert slow.band_shares()[2] > 0.5 > 0.2 > fast.band_shares()[2]
    assert slow.msd[-1] > 3 * fast.msd[-1]


def test_written_table_and_figure_are_reproducible(tmp_path):
    spectra = write_noise_spectra(tmp_path, steps=1000, n_streams=4, seed=3)
    table = (tmp_path / "table.md").read_text()
    assert table == spectra_table(spectra)
    assert (tmp_path / "noise_spectra.png").stat().st_size > 10_000
    assert [s.label for s in spectra] == [arm.label for arm in SPECTRUM_ARMS]
    assert all(f"| {arm.label} |" in table for arm in SPECTRUM_ARMS)
    again = measure(SPECTRUM_ARMS[-1], steps=1000, n_streams=4, seed=3)
    np.testing.assert_array_equal(again.msd, spectra[-1].msd)

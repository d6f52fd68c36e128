from pathlib import Path

import numpy as np
import pytest

from perlin_rl.figures.noise_demo import TABLE_COLUMNS, noise_statistics

T, ROLLOUTS = 2000, 256


@pytest.fixture(scope="module")
def white_stats():
    x = np.random.default_rng(0).standard_normal((T, ROLLOUTS))
    return noise_statistics(x)


def test_white_moments_and_no_autocorrelation(white_stats):
    # T * ROLLOUTS = 512k values: the pooled mean has sd 1.4e-3 and the std about 1e-3.
    assert abs(white_stats["mean"]) < 0.01
    assert white_stats["std"] == pytest.approx(1.0, abs=0.01)
    assert abs(white_stats["lag1_autocorr"]) < 0.01
    assert white_stats["msj"] == pytest.approx(2.0, rel=0.02)


def test_white_rollout_drift_matches_sampling_theory(white_stats):
    # A rollout's mean has sd 1/sqrt(T); its std has sd 1/sqrt(2T), so E|std - 1| is
    # sqrt(2/pi)/sqrt(2T). Over 256 rollouts either estimate is within ~10% (1 sd: 4.4%).
    assert white_stats["rollout_mean_spread"] == pytest.approx(1 / np.sqrt(T), rel=0.15)
    expected_drift = np.sqrt(2 / np.pi) / np.sqrt(2 * T)
    assert white_stats["rollout_std_drift"] == pytest.approx(expected_drift, rel=0.15)


def test_a_constant_offset_per_rollout_is_measured_as_mean_spread():
    offsets = np.linspace(-1, 1, ROLLOUTS)
    x = np.random.default_rng(1).standard_normal((T, ROLLOUTS)) * 0.01 + offsets
    stats = noise_statistics(x)
    assert stats["rollout_mean_spread"] == pytest.approx(offsets.std(), rel=0.01)
    assert stats["rollout_std_drift"] == pytest.approx(0.99, abs=0.001)


def test_docs_show_and_describe_every_column_of_the_table():
    docs = (Path(__file__).parents[2] / "docs" / "noise.md").read_text()
    section = docs.split("## Per-kind statistics")[1].split("\n## ")[0]
    assert "| " + " | ".join(TABLE_COLUMNS) + " |" in section
    for column in TABLE_COLUMNS[1:]:
        assert f"**{column}**" in section, column

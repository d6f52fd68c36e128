import pytest

import perlin_rl.metrics as metrics
from perlin_rl.metrics import statistics


def test_statistics_are_reexported_lazily():
    assert metrics.iqm_ci is statistics.iqm_ci
    assert metrics.normalize_to_best is statistics.normalize_to_best
    assert set(metrics.__all__) >= {"coverage", "mean_squared_jerk", "iqm", "mean_se"}


def test_unknown_attribute_raises():
    with pytest.raises(AttributeError, match="no_such_metric"):
        _ = metrics.no_such_metric

"""Fixtures of the SB3 integration tests."""

from __future__ import annotations

import pytest
from stable_baselines3.common.logger import Logger

from .helpers import CaptureWriter


@pytest.fixture
def capture() -> tuple[Logger, CaptureWriter]:
    writer = CaptureWriter()
    return Logger(folder=None, output_formats=[writer]), writer

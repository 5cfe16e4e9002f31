"""Shared fixtures. Published numbers that tests check against live here, with their source."""

from __future__ import annotations

import numpy as np
import pytest

from x33ftc_ctrl.data.aircraft import load_vehicle
from x33ftc_ctrl.law.vehicle import Vehicle

# The paper, Section 4: X-33 reentry inertia (slug*ft^2).
J0_PAPER = np.array(
    [[554486.0, 0.0, -23002.0], [0.0, 1136949.0, 0.0], [-23002.0, 0.0, 1376852.0]]
)
PAPER_SURFACE_ORDER = ("rei", "lei", "rft", "lft", "rvr", "lvr", "reo", "leo")


@pytest.fixture(scope="session")
def vehicle() -> Vehicle:
    return load_vehicle()

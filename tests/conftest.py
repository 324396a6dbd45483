"""Test-wide set-up: the shared builders in ``tests/support`` are importable from every test
directory (``from vehicle_builders import two_axle_unit``)."""

from __future__ import annotations

import sys
from pathlib import Path

_SUPPORT = str(Path(__file__).parent / "support")
if _SUPPORT not in sys.path:
    sys.path.insert(0, _SUPPORT)

"""``roadtrain drive county-road --mpc-solver ipopt|rti``: the option is checked (issue 12)."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from roadtrain.cli.county_road import county_road_drive
from roadtrain.cli.main import app
from roadtrain.errors import RoadtrainValidationError


def test_unknown_mpc_solver_is_refused_by_the_command(tmp_path: Path) -> None:
    result = CliRunner().invoke(
        app,
        [
            "drive",
            "county-road",
            "--strategy",
            "mpc",
            "--mpc-solver",
            "sqp",
            "--out",
            str(tmp_path),
        ],
    )
    assert result.exit_code == 2
    assert "mpc-solver" in result.output
    assert "Traceback" not in result.output


def test_unknown_mpc_solver_is_refused_by_the_function(tmp_path: Path) -> None:
    with pytest.raises(RoadtrainValidationError, match="mpc_solver"):
        county_road_drive("a_double_6x4", "mpc", tmp_path, mpc_solver="sqp")

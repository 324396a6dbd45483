"""`roadtrain pbs` prints the table and writes the report."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from roadtrain.cli.main import app


def test_pbs_command_writes_report(tmp_path: Path) -> None:
    result = CliRunner().invoke(
        app, ["pbs", "tractor_semitrailer_6x2", "--scheme", "ntc", "--out", str(tmp_path)]
    )
    assert result.exit_code == 0, result.output
    assert "Startability" in result.output and "network level reached" in result.output
    assert (tmp_path / "report.html").is_file()
    assert (tmp_path / "results.json").is_file()
    assert any((tmp_path / "traces").glob("*.parquet"))


def test_pbs_command_bad_name(tmp_path: Path) -> None:
    result = CliRunner().invoke(app, ["pbs", "no_such_set", "--out", str(tmp_path)])
    assert result.exit_code == 2


def test_pbs_command_rejects_speeds_before_assessing(tmp_path: Path) -> None:
    """Issue 10: --speed 0, negative, NaN and 1 km/h are errors, not verdicts."""
    for speed in ("0", "-80", "nan", "1"):
        result = CliRunner().invoke(
            app, ["pbs", "tractor_semitrailer_6x2", "--speed", speed, "--out", str(tmp_path)]
        )
        assert result.exit_code == 2, (speed, result.output)
        assert "speed" in result.output and "level" not in result.output
    result = CliRunner().invoke(
        app,
        ["pbs", "tractor_semitrailer_6x2", "--speed", "1", "--override-conditions"],
    )
    assert result.exit_code == 2  # walking pace is never a high-speed test


@pytest.mark.parametrize("workers", ["0", "-1", "99999999999"])
def test_pbs_sensitivity_rejects_bad_workers(tmp_path: Path, workers: str) -> None:
    result = CliRunner().invoke(
        app,
        [
            "pbs",
            "tractor_semitrailer_6x2",
            "--sensitivity",
            "--workers",
            workers,
            "--out",
            str(tmp_path),
        ],
    )
    assert result.exit_code == 2 and "--workers" in result.output
    assert "must be in [1, 256]" in result.output  # a clear error, not an OverflowError


@pytest.mark.slow
def test_pbs_sensitivity_runs_as_a_resumable_campaign(tmp_path: Path) -> None:
    """`--sensitivity` goes through the campaign layer: rows per variant, resumed on a rerun."""
    args = [
        "pbs",
        "tractor_semitrailer_6x2",
        "--sensitivity",
        "--workers",
        "1",
        "--out",
        str(tmp_path),
    ]
    first = CliRunner().invoke(app, args)
    assert first.exit_code == 0, first.output
    summary = json.loads((tmp_path / "sensitivity.json").read_text())
    assert summary["n_variants"] == len(summary["variants"]) >= 10
    assert {s["standard"] for s in summary["standards"]} >= {"yaw-damping", "tail-swing"}
    runs = sorted((tmp_path / "sensitivity" / "runs").rglob("*.parquet"))
    assert len(runs) > summary["n_variants"]  # one file per run, plus results.parquet
    again = CliRunner().invoke(app, args)
    assert again.exit_code == 0, again.output
    assert json.loads((tmp_path / "sensitivity.json").read_text()) == summary

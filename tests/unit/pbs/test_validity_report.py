"""The model-validity report (issue 13, "validity reports"): ``roadtrain simulate --report``
shows a run's status, the ranges it left and the channels that left them; the PBS report lists
the validity of every run behind its standards."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from typer.testing import CliRunner

from roadtrain import pbs
from roadtrain.cli.common import EXIT_NOT_OK
from roadtrain.cli.main import app
from roadtrain.parameter_sets import load_combination
from roadtrain.viz.pbs_report import pbs_report
from roadtrain.viz.validity_report import channels_left

from .test_pbs_report import _table


def _simulate(tmp_path: Path, g: str) -> tuple[int, str, Path]:
    report = tmp_path / "validity.html"
    result = CliRunner().invoke(
        app,
        [
            "simulate",
            "tractor_semitrailer_6x2",
            "--manoeuvre",
            "step",
            "--lateral-acceleration-g",
            g,
            "--out",
            str(tmp_path),
            "--report",
            str(report),
        ],
    )
    return result.exit_code, result.output, report


def test_a_run_outside_its_range_names_the_channels_that_left_it(tmp_path: Path) -> None:
    code, output, report = _simulate(tmp_path, "0.9")  # a linear tyre far beyond friction
    assert code == EXIT_NOT_OK, output
    page = report.read_text(encoding="utf-8")
    (row,) = _table(page, "validity-table")
    assert row["status"] == "outside range" and row["completed"] == "True"
    assert "tyre slip beyond the tyre law's range" in row["ranges left"]
    assert "beyond the available friction" in row["ranges left"]
    channels = row["channels"].split(", ")
    assert {"ay_0", "ay_1"} <= set(channels)
    slip = [c for c in channels if c.startswith("slip_")]
    assert slip, channels
    # independent check: the named axle's slip is the value the guard printed
    trace = pq.read_table(tmp_path / "tractor_semitrailer_6x2_step.parquet").to_pandas()
    worst = row["ranges left"].split("worst unit ")[1]
    unit, axle = worst.split(":")[0].split(" axle ")
    printed = float(worst.split("slip ")[1].split(" ")[0])
    assert f"slip_{unit}_{axle}" in slip
    assert float(np.max(np.abs(trace[f"slip_{unit}_{axle}"]))) == pytest.approx(printed, rel=5e-3)
    assert 'id="validity-tractor-semitrailer-6x2-step"' in page  # the channels' figure


def test_a_run_within_its_range_says_so(tmp_path: Path) -> None:
    code, output, report = _simulate(tmp_path, "0.1")
    assert code == 0, output
    (row,) = _table(report.read_text(encoding="utf-8"), "validity-table")
    assert row["status"] == "within range" and row["ranges left"] == "-"


def test_channels_left_reads_every_guard_message() -> None:
    class Run:
        channels = {k: np.zeros(3) for k in ("articulation_0", "steer_0_0", "vx_0", "ay_0")}

    run = Run()
    assert channels_left(run, "articulation 0 reaches 95.0 deg, beyond the limit") == [
        "articulation_0"
    ]
    assert channels_left(run, "road-wheel angle reaches 55.0 deg") == ["steer_0_0"]
    assert channels_left(run, "reversing (forward speed -1 m/s)") == ["vx_0"]


def test_pbs_report_lists_the_validity_of_every_run() -> None:
    report = pbs.assess(
        load_combination("tractor_semitrailer_6x2"),
        "ntc",
        standards=["rearward-amplification", "yaw-damping"],
    )
    page = pbs_report(report).html()
    rows = {r["run"]: r for r in _table(page, "validity-table")}
    assert set(rows) == {"lane_change", "pulse_steer"}
    for name, row in rows.items():
        trace = report.result(
            "rearward-amplification" if name == "lane_change" else "yaw-damping"
        ).trace[name]
        assert row["status"] == ("within range" if not trace.violations else "outside range")

"""``roadtrain drive`` end to end (a short drive)."""

from __future__ import annotations

import json

import pyarrow.parquet as pq
import pytest
from typer.testing import CliRunner

from roadtrain.cli.main import app
from roadtrain.tsp import CONSTRAINTS

runner = CliRunner()


def test_drive_writes_the_cycle_log_and_a_summary(tmp_path) -> None:  # type: ignore[no-untyped-def]
    result = runner.invoke(
        app, ["drive", "blind-spot-right-v1", "--duration", "0.3", "--out", str(tmp_path)]
    )
    assert result.exit_code == 0, result.output
    table = pq.read_table(tmp_path / "blind-spot-right-v1_cycles.parquet").to_pandas()
    # one row per candidate per cycle, one chosen per cycle, a signed margin per constraint
    assert table.groupby("time")["chosen"].sum().eq(1).all()
    assert len(table["time"].unique()) == 3
    for name in CONSTRAINTS:
        assert f"margin_{name}" in table.columns
    assert (tmp_path / "blind-spot-right-v1_summary.json").exists()


def test_drive_reports_an_unknown_scenario_clearly(tmp_path) -> None:  # type: ignore[no-untyped-def]
    result = runner.invoke(app, ["drive", "nope", "--out", str(tmp_path)])
    assert result.exit_code == 2
    assert "unknown" in result.output
    assert "Traceback" not in result.output
    result = runner.invoke(
        app, ["drive", "county-road", "--strategy", "nope", "--out", str(tmp_path)]
    )
    assert result.exit_code == 2


@pytest.mark.slow
def test_drive_county_road_with_the_driver_model(tmp_path) -> None:  # type: ignore[no-untyped-def]
    # the county-road scenario runs roadtrain.automation.drive_county_road (papers 1-2)
    result = runner.invoke(
        app, ["drive", "county-road", "--strategy", "driver", "--out", str(tmp_path)]
    )
    assert result.exit_code == 0, result.output
    summary = json.loads((tmp_path / "county_road_driver.json").read_text(encoding="utf-8"))
    assert summary["metrics"]["lane_clearance"] > 0.0  # every axle and corner stayed in lane
    assert 0.0 < summary["metrics"]["mean_speed"] <= 19.44 + 0.5


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["drive", "overtake-v1", "--duration", "-1"], "must be > 0"),
        (["drive", "overtake-v1", "--duration", "nan"], "must be a finite number"),
        (["drive", "[/]"], "unknown"),
    ],
)
def test_drive_rejects_hostile_input_with_one_line(tmp_path, args, message) -> None:  # type: ignore[no-untyped-def]
    # review: these ended in numpy/rich tracebacks (zero-size reduction, NaN to int, MarkupError)
    result = runner.invoke(app, [*args, "--out", str(tmp_path)])
    assert result.exit_code == 2, result.output
    assert message in result.output and "Traceback" not in result.output


def test_demo_checks_its_output_folder_first(tmp_path) -> None:  # type: ignore[no-untyped-def]
    target = tmp_path / "a_file"
    target.write_text("keep me", encoding="utf-8")
    result = runner.invoke(app, ["demo", "--quick", "--out", str(target)])
    assert result.exit_code == 2 and "must be a directory" in result.output
    assert target.read_text(encoding="utf-8") == "keep me"  # nothing a user saved is lost


def test_drive_ltr_replay_reports_the_peak_per_group_and_the_gaps(tmp_path) -> None:  # type: ignore[no-untyped-def]
    result = runner.invoke(
        app,
        ["drive", "overtake-v1", "--duration", "0.3", "--ltr-replay", "--ltr-every", "2",
         "--out", str(tmp_path)],
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    summary = json.loads((tmp_path / "overtake-v1_summary.json").read_text(encoding="utf-8"))
    assert summary["ltr_replays"] == 2  # cycles 1 and 3 of 3
    assert len(summary["ltr_peak_per_group"]) == 2  # the A-double's two roll-coupled groups
    assert summary["ltr_cycles_over_limit"] == 0 and summary["ltr_limit"] == 0.6
    # the overtake starts at once: one lane change, its gaps reported beside the study's
    assert summary["manoeuvres"][0] == "lane-change-left"
    assert len(summary["lead_gaps_s"]) == 1 and len(summary["lag_gaps_s"]) == 1
    assert "0.85" in summary["simulator_study_gaps_s"]
    assert summary["tractor_only_missed_cycles"] == 0


@pytest.mark.parametrize(
    ("args", "message"), [(["--ltr-limit", "1.5"], "<= 1"), (["--ltr-every", "0"], ">= 1")]
)
def test_drive_ltr_options_are_checked(tmp_path, args, message) -> None:  # type: ignore[no-untyped-def]
    result = runner.invoke(app, ["drive", "overtake-v1", *args, "--out", str(tmp_path)])
    assert result.exit_code == 2, result.output
    assert message in result.output and "Traceback" not in result.output

"""Campaigns: spec expansion, recorded rows against closed forms, failures, resume, executors."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from roadtrain.campaign.runner import Executor, run_campaign
from roadtrain.campaign.spec import Sampling, UniformRange, load_spec, parse_spec
from roadtrain.campaign.store import METADATA_COLUMNS
from roadtrain.errors import RoadtrainValidationError

HERE = Path(__file__).parent


def pendulum_spec(**extra: object) -> dict[str, object]:
    spec: dict[str, object] = {
        "name": "pendulum",
        "function": "campaign_functions:pendulum",
        "axes": {"length": [0.5, 1.0, 2.0], "amplitude_deg": [5.0, 30.0]},
    }
    spec.update(extra)
    return spec


def values(table: pd.DataFrame) -> pd.DataFrame:
    return table.drop(columns=list(METADATA_COLUMNS)).reset_index(drop=True)


@pytest.fixture(autouse=True)
def _helpers_importable(monkeypatch: pytest.MonkeyPatch) -> None:
    # spawned worker processes inherit sys.path, so they import the helper module too
    monkeypatch.syspath_prepend(str(HERE))


def test_grid_expands_every_combination_last_axis_fastest() -> None:
    cases = parse_spec(pendulum_spec()).cases()
    assert [c.index for c in cases] == list(range(6))
    assert [(c.params["length"], c.params["amplitude_deg"]) for c in cases[:3]] == [
        (0.5, 5.0),
        (0.5, 30.0),
        (1.0, 5.0),
    ]
    assert len({c.run_id for c in cases}) == 6


def test_random_sample_is_reproducible_and_inside_its_ranges() -> None:
    data = {
        "name": "r",
        "function": "campaign_functions:pendulum",
        "sampling": "random",
        "samples": 50,
        "seed": 3,
        "axes": {"length": {"low": 1.0, "high": 2.0}, "amplitude_deg": [5.0, 10.0]},
    }
    spec = parse_spec(data)
    assert spec.sampling is Sampling.RANDOM
    assert isinstance(spec.axes["length"], UniformRange)
    a, b = spec.cases(), parse_spec(data).cases()
    assert [c.params for c in a] == [c.params for c in b]
    lengths = np.array([c.params["length"] for c in a])
    assert lengths.min() >= 1.0 and lengths.max() <= 2.0
    assert {c.params["amplitude_deg"] for c in a} == {5.0, 10.0}
    other = parse_spec({**data, "seed": 4}).cases()
    assert [c.params for c in other] != [c.params for c in a]


def test_run_id_changes_when_a_parameter_changes() -> None:
    a = parse_spec(pendulum_spec(fixed={"pause": 0.0})).cases()
    b = parse_spec(pendulum_spec(fixed={"pause": 0.001})).cases()
    assert all(x.run_id != y.run_id for x, y in zip(a, b, strict=True))


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"colour": 1}, "colour"),
        ({"run": "lane-change"}, "run"),
        ({"sampling": "latin"}, "sampling"),
        ({"axes": {"length": {"low": 1, "high": 2}}}, "axes.length"),
        ({"axes": {"length": []}}, "axes.length"),
        ({"samples": "ten"}, "samples"),
        ({"fixed": {"length": 1.0}}, "axes.length"),
    ],
)
def test_bad_spec_names_the_field(change: dict[str, object], field: str) -> None:
    with pytest.raises(RoadtrainValidationError) as info:
        parse_spec(pendulum_spec(**change), "spec.yaml")
    assert info.value.field == field
    assert "spec.yaml" in str(info.value)


def test_unknown_run_kind_is_recorded_as_a_failure_with_its_message(tmp_path: Path) -> None:
    spec = parse_spec({"name": "x", "run": "moon-landing", "axes": {"a": [1]}})
    result = run_campaign(spec, tmp_path, executor=Executor.SERIAL)
    assert result.table["status"].tolist() == ["error"]
    assert "unknown run kind" in result.table["error"][0]


def test_rows_hold_the_closed_form_and_a_failing_run_does_not_stop_the_others(
    tmp_path: Path,
) -> None:
    spec = parse_spec(pendulum_spec(axes={"length": [1.0, -1.0, 4.0], "amplitude_deg": [20.0]}))
    result = run_campaign(spec, tmp_path, executor=Executor.SERIAL)
    table = result.table
    assert table["status"].tolist() == ["ok", "error", "ok"]
    assert "ValueError: length = -1.0: must be > 0" in table["error"][1]
    # T0 = 2 pi sqrt(L / g); the 4 m pendulum has twice the period of the 1 m one
    assert table["t0"][0] == pytest.approx(2 * math.pi * math.sqrt(1.0 / 9.81), rel=1e-12)
    assert table["t0"][2] / table["t0"][0] == pytest.approx(2.0, rel=1e-12)
    # 20 deg: the exact large-amplitude period is 1.00767 T0 (complete elliptic integral)
    assert table["t"][0] / table["t0"][0] == pytest.approx(1.00767, abs=2e-5)
    stored = pd.read_parquet(tmp_path / "results.parquet")
    pd.testing.assert_frame_equal(values(stored), values(table))
    assert len(list((tmp_path / "runs").glob("*.parquet"))) == 3


def test_resume_runs_only_the_missing_runs_and_gives_the_same_rows(tmp_path: Path) -> None:
    spec = parse_spec(pendulum_spec())
    first = run_campaign(spec, tmp_path, executor=Executor.SERIAL)
    victim = sorted((tmp_path / "runs").glob("*.parquet"))[2]
    victim.unlink()
    (tmp_path / "runs" / ".left-over.parquet.123.tmp").write_text("half a file")
    second = run_campaign(spec, tmp_path, executor=Executor.SERIAL)
    assert (second.resumed, second.executed) == (5, 1)
    pd.testing.assert_frame_equal(values(second.table), values(first.table))
    assert not list((tmp_path / "runs").glob(".*.tmp"))


def test_failed_runs_are_kept_on_resume_unless_retried(tmp_path: Path) -> None:
    spec = parse_spec(pendulum_spec(axes={"length": [-1.0, 1.0], "amplitude_deg": [5.0]}))
    run_campaign(spec, tmp_path, executor=Executor.SERIAL)
    assert run_campaign(spec, tmp_path, executor=Executor.SERIAL).executed == 0
    assert run_campaign(spec, tmp_path, executor=Executor.SERIAL, retry_failed=True).executed == 1


def test_local_process_pool_gives_the_serial_rows(tmp_path: Path) -> None:
    spec = parse_spec(pendulum_spec())
    serial = run_campaign(spec, tmp_path / "serial", executor=Executor.SERIAL)
    seen = []
    pooled = run_campaign(spec, tmp_path / "pool", workers=2, progress=seen.append)
    pd.testing.assert_frame_equal(values(pooled.table), values(serial.table))
    assert [p.done for p in seen] == list(range(1, 7))
    assert seen[-1].eta == 0.0


def test_dask_local_cluster_gives_the_serial_rows(tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    spec = parse_spec(pendulum_spec())
    serial = run_campaign(spec, tmp_path / "serial", executor=Executor.SERIAL)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, dashboard_address=":0"
    ) as cluster:
        dask = run_campaign(spec, tmp_path / "dask", scheduler=cluster.scheduler_address)
    pd.testing.assert_frame_equal(values(dask.table), values(serial.table))


def test_lane_change_run_kind_matches_the_pbs_lane_change(tmp_path: Path) -> None:
    from roadtrain.models import OneTrackModel, linearise
    from roadtrain.parameter_sets import load_combination
    from roadtrain.pbs.lane_change import LaneChange, run_lane_change

    spec_file = tmp_path / "spec.yaml"
    spec_file.write_text(
        "name: lc\nrun: lane-change\nfixed:\n  combination: tractor_semitrailer_6x2\n"
        "axes:\n  speed_kmh: [80]\n  load_scale: [1.0, 0.5]\n"
    )
    result = run_campaign(load_spec(spec_file), tmp_path / "out", executor=Executor.SERIAL)
    assert result.table["status"].tolist() == ["ok", "ok"]
    model = OneTrackModel(load_combination("tractor_semitrailer_6x2"))
    run = run_lane_change(model, linearise(model, 80 / 3.6), LaneChange(speed=80 / 3.6))
    direct = float(np.max(np.abs(run.result["ay_1"])) / np.max(np.abs(run.result["ay_0"])))
    assert result.table["rearward_amplification"][0] == pytest.approx(direct, rel=1e-12)
    # a lighter semitrailer changes the response (the load case reaches the model)
    assert result.table["rearward_amplification"][1] != pytest.approx(direct, rel=1e-6)


def test_campaign_result_renders_in_jupyter(tmp_path: Path) -> None:
    result = run_campaign(parse_spec(pendulum_spec()), tmp_path, executor=Executor.SERIAL)
    page = result._repr_html_()
    assert page.startswith("<iframe srcdoc=")
    assert "campaign-summary" in page and "t0 against length" in page


def test_campaign_command_writes_results_and_the_summary_report(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from roadtrain.cli.main import app

    spec = tmp_path / "spec.yaml"
    spec.write_text(
        "name: pendulum\nfunction: campaign_functions:pendulum\n"
        "axes:\n  length: [1.0, -2.0]\n  amplitude_deg: [10.0]\n"
    )
    out = tmp_path / "out"
    result = CliRunner().invoke(
        app, ["campaign", str(spec), "--out", str(out), "--executor", "serial"]
    )
    assert result.exit_code == 0, result.output
    assert '"failed": 1' in result.output and "length = -2.0" in result.output
    page = (out / "summary.html").read_text(encoding="utf-8")
    assert 'id="campaign-failures"' in page and "t0 against length" in page
    assert len(pd.read_parquet(out / "results.parquet")) == 2


def test_campaign_command_reports_a_bad_spec_without_a_traceback(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from roadtrain.cli.main import app

    spec = tmp_path / "spec.yaml"
    spec.write_text("name: x\nrun: lane-change\nsampling: latin\n")
    result = CliRunner().invoke(app, ["campaign", str(spec), "--out", str(tmp_path / "o")])
    assert result.exit_code == 2
    assert "sampling" in result.output and "Traceback" not in result.output


def test_tsp_safety_campaign_runs_through_the_campaign_runner(tmp_path: Path) -> None:
    # issue 13: the TSP safety campaign runs through the campaign layer; its rows equal the
    # TSP package's own safety campaign for the same seeds (no physics of its own)
    from roadtrain.tsp.campaign import outcome_from_row, outcome_row, safety_campaign

    spec = parse_spec(
        {
            "name": "tsp-safety",
            "run": "tsp-safety",
            "fixed": {"generator": "v2"},
            "axes": {"seed": [3, 4], "duration": [1.0], "n_vehicles": [8]},
        }
    )
    table = run_campaign(spec, tmp_path, executor=Executor.SERIAL).table
    assert table["status"].tolist() == ["ok", "ok"]
    direct = safety_campaign([3, 4], duration=1.0, n_vehicles=8, generator="v2").outcomes
    for k, outcome in enumerate(direct):
        expected = outcome_row(outcome)
        for key, value in expected.items():
            assert table[key][k] == value, key
        # and the row reads back to the same outcome (the 10,000-seed report reads the rows)
        assert outcome_from_row(table.iloc[k].to_dict()) == outcome
        assert not table["collided"][k] and not table["left_road"][k]

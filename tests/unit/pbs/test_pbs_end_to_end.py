"""Acceptance 6 and 7: every shipped combination assesses end to end, the report opens, and the
A-double / tractor-semitrailer values match the stored regression table."""

from __future__ import annotations

import json
from html.parser import HTMLParser
from pathlib import Path

import pytest

from roadtrain import pbs
from roadtrain.parameter_sets import list_combinations, load_combination
from roadtrain.pbs import Status
from roadtrain.viz.pbs_report import write_report

REFERENCE = Path(__file__).parents[2] / "reference" / "pbs" / "regression_ntc.json"

#: Values that come from the roll model rather than from pbs: their numbers are not guarded here.
_ROLL_MODEL_DEPENDENT = {"static-rollover-threshold"}


class _Collector(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.images: list[str] = []
        self.rows = 0
        self.tags: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append(tag)
        if tag == "img":
            self.images.append(dict(attrs).get("src") or "")
        if tag == "tr":
            self.rows += 1


@pytest.fixture(scope="module")
def reports() -> dict[str, pbs.AssessmentReport]:
    return {name: pbs.assess(load_combination(name), "ntc") for name in list_combinations()}


@pytest.mark.parametrize("name", list_combinations())
def test_full_assessment_runs(reports: dict[str, pbs.AssessmentReport], name: str) -> None:
    report = reports[name]
    assert len(report) == len(pbs.STANDARDS)
    for r in report:
        if r.status in (Status.NOT_ASSESSED, Status.FAILED_TO_COMPLETE):
            assert r.value is None and r.message
        else:
            assert r.value is not None and r.value == r.value  # finite, not NaN


def test_report_opens(reports: dict[str, pbs.AssessmentReport], tmp_path: Path) -> None:
    report = reports["a_double_6x4"]
    files = write_report(report, tmp_path)
    parser = _Collector()
    page = files["html"].read_text(encoding="utf-8")
    parser.feed(page)
    assert parser.images == []  # every figure is an interactive plotly figure now
    for ident in (
        "pbs-table",
        "vehicle-drawing",
        "pbs-lane-change-paths",
        "pbs-lane-change-ay",
        "pbs-swept-path",
        "pbs-yaw-damping",
        "validity-table",
    ):
        assert f'id="{ident}"' in page, ident
    data = json.loads(files["json"].read_text(encoding="utf-8"))
    assert [r["standard"] for r in data["results"]] == [s.info.standard for s in pbs.STANDARDS]
    import pyarrow.parquet as pq

    lane = pq.read_table(files["trace:lane_change"])
    assert "axle_y_0_0" in lane.column_names


def test_sweden_scheme_runs() -> None:
    report = pbs.assess(load_combination("tractor_semitrailer_6x2"), "sweden")
    assert report.result("rearward-amplification").settings["speed_kmh"] == pytest.approx(80.0)


@pytest.mark.parametrize("name", ["a_double_6x4", "tractor_semitrailer_6x2"])
def test_regression_table(reports: dict[str, pbs.AssessmentReport], name: str) -> None:
    """Guards against silent changes; see tests/reference/pbs/README.md for provenance."""
    stored = json.loads(REFERENCE.read_text(encoding="utf-8"))[name]
    for r in reports[name]:
        expected = stored[r.standard]
        if r.standard in _ROLL_MODEL_DEPENDENT:
            # owned by roadtrain.models.rollover (its own tests); RA's pass/fail follows from it
            continue
        assert r.status.value == expected["status"], r.standard
        if expected["value"] is None:
            assert r.value is None
        else:
            assert r.value == pytest.approx(expected["value"], rel=2e-3, abs=1e-4), r.standard


def write_regression_table() -> None:
    """Regenerate the stored table (run by hand after a deliberate change; see README)."""
    out = {}
    for name in ("a_double_6x4", "tractor_semitrailer_6x2"):
        report = pbs.assess(load_combination(name), "ntc")
        out[name] = {
            r.standard: {"value": r.value, "unit": r.unit, "status": r.status.value} for r in report
        }
    REFERENCE.write_text(json.dumps(out, indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":
    write_regression_table()

"""Acceptance 3: every limit has a clause, and the limit table equals the cited values kept with
provenance in tests/reference/pbs/limits.json; schemes are kept apart."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from roadtrain import pbs
from roadtrain.errors import RoadtrainValidationError
from roadtrain.pbs import Scheme, Status
from roadtrain.pbs.conditions import check_speed
from roadtrain.pbs.limits import LIMITS, PROVENANCE_FILE, REFERENCE, SCHEME_STANDARDS

ROOT = Path(__file__).resolve().parents[3]
REF = json.loads((ROOT / "tests/reference/pbs/limits.json").read_text())


def test_limit_table_equals_the_cited_values() -> None:
    cited = {(r["standard"], Scheme(r["scheme"])): r for r in REF["limits"]}
    assert set(cited) == set(LIMITS)
    for key, row in LIMITS.items():
        ref = cited[key]
        assert row.comparison.value == ref["comparison"], key
        assert row.levels == pytest.approx(tuple(ref["levels"]), abs=1e-12), key
        assert row.unit == ref["unit"], key
        assert row.document == ref["document"], key
        assert row.clause == ref["clause"], key
        assert row.provenance.name.lower() == ref["provenance"], key


def test_rtac_reference_measures_equal_the_cited_values() -> None:
    cited = {r["standard"]: r for r in REF["reference_measures"]}
    assert set(cited) == set(REFERENCE)
    for name, row in REFERENCE.items():
        assert row.levels == tuple(cited[name]["levels"])
        assert (name, Scheme.NTC) not in LIMITS  # never an NTC level


def test_every_limit_has_a_clause_and_a_resolvable_provenance() -> None:
    assert (ROOT / PROVENANCE_FILE).is_file()
    for info in (s.info for s in pbs.STANDARDS):
        for scheme, limit in info.limits.items():
            assert "Rules" in limit.source or "Regulation" in limit.source, info.standard
            assert PROVENANCE_FILE in limit.source
            assert scheme in SCHEME_STANDARDS


def test_swedish_scheme_judges_stopping_distance_only_and_claims_no_level() -> None:
    sweden = [s for (s, scheme) in LIMITS if scheme is Scheme.SWEDEN]
    assert sweden == ["stopping-distance"]
    from roadtrain.parameter_sets import load_combination

    report = pbs.assess(
        load_combination("tractor_semitrailer_6x2"),
        "sweden",
        standards=["stopping-distance", "startability"],
    )
    assert report.result("stopping-distance").status in (Status.PASSED, Status.FAILED)
    assert report.result("startability").status is Status.REPORTED
    assert report.network_level is None
    assert "no (verified) limit" in report.network_level_note


@pytest.mark.parametrize("kmh", [0.0, -80.0, math.nan, math.inf, 1.0, 30.0])
def test_speeds_never_accepted(kmh: float) -> None:
    for override in (False, True):
        with pytest.raises(RoadtrainValidationError, match="speed"):
            check_speed(kmh / 3.6, Scheme.NTC, override=override)


def test_speed_outside_the_conditions_needs_an_override_and_is_reported() -> None:
    assert check_speed(80.5 / 3.6, Scheme.SWEDEN) == ""  # its one test speed
    for kmh in (88.0, 95.0, 100.0):  # one speed cannot replace both NTC test speeds
        with pytest.raises(RoadtrainValidationError, match="test speeds are 88, 100 km/h"):
            check_speed(kmh / 3.6, Scheme.NTC)
    note = check_speed(95.0 / 3.6, Scheme.NTC, override=True)
    assert "OUTSIDE THE TEST CONDITIONS" in note
    from .vehicles import rigid_truck

    report = pbs.assess(
        rigid_truck(), "ntc", speed=95 / 3.6, standards=["yaw-damping"], override_conditions=True
    )
    assert report.conditions_note == note
    assert all(note in r.message for r in report)
    assert report.network_level is None


def test_table_rows_are_the_one_limit_shape() -> None:
    """Item 4: a table row *is* a Limit (one shape, one level rule), citing its own clause."""
    from roadtrain.pbs.common import Comparison, Limit
    from roadtrain.pbs.limits import LIMITS

    for row in LIMITS.values():
        assert isinstance(row, Limit)
        assert row.source.startswith(f"{row.document}, {row.clause}")
        plain = row.limit()
        assert type(plain) is Limit and (plain.comparison, plain.levels) == (
            row.comparison,
            row.levels,
        )
        edge = row.levels[-1]  # exactly on the last level's limit: that level is met
        assert row.level_reached(edge) == plain.level_reached(edge) is not None
        beyond = edge * 1.5 + 1.0 if row.comparison is Comparison.AT_MOST else edge - 1.0
        assert row.level_reached(beyond) is None

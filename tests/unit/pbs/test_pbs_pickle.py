"""A PBS result crosses processes (campaign workers, the demo's concurrent PBS stage)."""

from __future__ import annotations

import pickle
from types import MappingProxyType

import pytest

from roadtrain import pbs
from roadtrain.parameter_sets import load_combination


def test_an_assessment_pickles_with_its_traces_and_stays_read_only() -> None:
    report = pbs.assess(
        load_combination("a_double_6x4"),
        "ntc",
        standards=["static-rollover-threshold", "rearward-amplification"],
    )
    back = pickle.loads(pickle.dumps(report))
    for before, after in zip(report, back, strict=True):
        assert after.standard == before.standard and after.status is before.status
        assert after.value == before.value
        assert dict(after.settings) == dict(before.settings)
        assert isinstance(after.settings, MappingProxyType)
        assert after.trace.keys() == before.trace.keys()
        with pytest.raises(TypeError):
            after.settings["speed"] = 0.0  # type: ignore[index]
    lane_change = next(r for r in back if r.standard == "rearward-amplification")
    result = lane_change.trace["lane_change"]
    original = next(r for r in report if r.standard == "rearward-amplification")
    assert (result["ay_0"] == original.trace["lane_change"]["ay_0"]).all()

"""Regression: the closed loop on three ``random-highway-v2`` seeds for 3 s chooses the same
manoeuvres, with the same least margins per constraint, as main's code before the speed work of
issue 14 part B (fused constraint pass, compiled traffic forecast).

The reference ``tests/reference/tsp/cycle_regression_v2.json`` was recorded with main's code at
commit 21ca3fd by ``tests/reference/tsp/record_cycle_regression.py`` (see its docstring), so
that the safety campaign run on that code stays valid for this one: decisions identical, least
margins within 1e-12 (an operation order may change), costs within 1e-12 relative.
"""

from __future__ import annotations

import importlib.util
import json
import math
import pathlib

import pytest

REF = pathlib.Path(__file__).parents[2] / "reference" / "tsp"


def _recorder():  # type: ignore[no-untyped-def]
    spec = importlib.util.spec_from_file_location("record", REF / "record_cycle_regression.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _close(a: float, b: float, tol: float) -> bool:
    if math.isinf(a) or math.isinf(b) or math.isnan(a) or math.isnan(b):
        return (a == b) or (math.isnan(a) and math.isnan(b))
    return abs(a - b) <= tol * max(1.0, abs(b))


def test_random_highway_v2_decisions_and_margins_equal_main() -> None:
    want = json.loads((REF / "cycle_regression_v2.json").read_text())
    got = _recorder().record()
    assert got["seeds"] == want["seeds"]
    for seed, ref in want["runs"].items():
        run = got["runs"][seed]
        assert run["chosen"] == ref["chosen"], f"seed {seed}: manoeuvres differ"
        assert len(run["log"]) == len(ref["log"])
        for new, old in zip(run["log"], ref["log"], strict=True):
            for key in ("time", "candidate", "feasible", "chosen"):
                assert new[key] == old[key], (seed, key, new, old)
            for key, value in old.items():
                if key.startswith("margin_") or key == "cost":
                    assert _close(new[key], value, 1e-12), (seed, old["time"], key, new[key], value)


if __name__ == "__main__":  # pragma: no cover
    pytest.main([__file__, "-q"])

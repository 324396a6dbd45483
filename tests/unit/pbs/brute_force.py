"""The independent figure of the sensitivity tests: the worst variant of a standard found by
a plain loop over :func:`roadtrain.pbs.assess` (failing first, then the lowest level, then
the value on the wrong side of the limit)."""

from __future__ import annotations

from typing import Any

from roadtrain import pbs
from roadtrain.pbs import Status


def brute_force_results(chosen: Any, standard: str) -> list[tuple[tuple[Any, ...], str, Any]]:
    """``(ranking key, variant label, result)`` of ``standard`` for every variant in
    ``chosen``, in their order (the worst has the largest key)."""
    brute = []
    for v in chosen:
        r = pbs.assess(v.combination, "ntc", speed_offset=v.speed_offset, standards=[standard])
        r = r.results[0]
        failing = r.status in (Status.FAILED, Status.FAILED_TO_COMPLETE)
        sign = -1.0 if r.limit is not None and r.limit.comparison.value == ">=" else 1.0
        brute.append(((failing, r.level or 0, sign * (r.value or 0.0)), v.label, r))
    return brute

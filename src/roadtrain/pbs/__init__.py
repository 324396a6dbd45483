"""Performance-based standards (PBS): every characteristic of thesis section 4.4, one module each.

>>> from roadtrain import pbs
>>> from roadtrain.parameter_sets import load_combination
>>> report = pbs.assess(load_combination("tractor_semitrailer_6x2"), scheme="ntc")
>>> report.result("rearward-amplification").value   # doctest: +SKIP

Each standard module carries its versioned manoeuvre id, the metric extraction, the limits per
level and scheme (from the clause-cited table :mod:`roadtrain.pbs.limits`, provenance in
``tests/reference/pbs/PROVENANCE.md``), the citation and an ``assess``
function returning a frozen :class:`~roadtrain.pbs.common.StandardResult`. A combination that
cannot perform a manoeuvre gets a "failed to complete: why" row; a standard whose model or data
are missing (SRT until the roll model lands) gets "not assessed".
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

from roadtrain.errors import RoadtrainError
from roadtrain.pbs import (
    acceleration_capability,
    braking_in_turn,
    downgrade_holding,
    friction_demand,
    frontal_swing,
    gradeability,
    lateral_clearance,
    low_speed_offtracking,
    rearward_amplification,
    rearward_amplification_single_sine,
    rollover,
    startability,
    steady_offtracking,
    stopping_distance,
    swept_path,
    tail_swing,
    tracking_ability,
    transient_offtracking,
    yaw_damping,
)
from roadtrain.pbs.common import (
    Comparison,
    Limit,
    ManoeuvreFailed,
    Scheme,
    StandardInfo,
    StandardResult,
    Status,
)
from roadtrain.pbs.context import Assessment
from roadtrain.pbs.limits import LIMITS, SCHEME_STANDARDS, reference_limit
from roadtrain.pbs.quasi_static import LowSpeedModel
from roadtrain.vehicle import Combination

__all__ = [
    "STANDARDS",
    "Assessment",
    "AssessmentReport",
    "Comparison",
    "Limit",
    "LowSpeedModel",
    "Scheme",
    "Standard",
    "StandardResult",
    "Status",
    "assess",
    "assess_standard",
]


@dataclass(frozen=True, slots=True)
class Standard:
    """A registered standard: its identity and the function that assesses it."""

    info: StandardInfo
    run: Callable[[Assessment], StandardResult]
    group: str


#: Every standard, in report order.
STANDARDS: tuple[Standard, ...] = (
    Standard(rearward_amplification.INFO, rearward_amplification.assess, "lateral, high speed"),
    Standard(
        rearward_amplification_single_sine.INFO,
        rearward_amplification_single_sine.assess,
        "lateral, high speed",
    ),
    Standard(transient_offtracking.INFO, transient_offtracking.assess, "lateral, high speed"),
    Standard(steady_offtracking.INFO, steady_offtracking.assess, "lateral, high speed"),
    Standard(yaw_damping.INFO, yaw_damping.assess, "lateral, high speed"),
    Standard(tracking_ability.INFO_TASP, tracking_ability.assess, "lateral, high speed"),
    Standard(tracking_ability.INFO_SLO, tracking_ability.assess_slo, "lateral, high speed"),
    Standard(rollover.INFO_LTR, rollover.assess_ltr, "lateral, high speed"),
    Standard(lateral_clearance.INFO, lateral_clearance.assess, "lateral, high speed"),
    Standard(swept_path.INFO, swept_path.assess, "lateral, low speed"),
    Standard(frontal_swing.INFO, frontal_swing.assess, "lateral, low speed"),
    Standard(tail_swing.INFO, tail_swing.assess, "lateral, low speed"),
    Standard(friction_demand.INFO, friction_demand.assess, "lateral, low speed"),
    Standard(low_speed_offtracking.INFO, low_speed_offtracking.assess, "lateral, low speed"),
    Standard(rollover.INFO_SRT, rollover.assess, "rollover"),
    Standard(startability.INFO_STARTABILITY, startability.assess, "longitudinal"),
    Standard(startability.INFO_GRADEABILITY_A, startability.assess_gradeability_a, "longitudinal"),
    Standard(gradeability.INFO, gradeability.assess, "longitudinal"),
    Standard(acceleration_capability.INFO, acceleration_capability.assess, "longitudinal"),
    Standard(stopping_distance.INFO, stopping_distance.assess, "longitudinal"),
    Standard(downgrade_holding.INFO, downgrade_holding.assess, "longitudinal"),
    Standard(braking_in_turn.INFO, braking_in_turn.assess, "longitudinal"),
)


@dataclass(frozen=True, slots=True)
class AssessmentReport:
    """All results of one assessment, in :data:`STANDARDS` order.

    ``conditions_note`` is non-empty when the test conditions were overridden (then no level is
    the scheme's and :attr:`network_level` is ``None``).
    """

    combination: Combination
    scheme: Scheme
    results: tuple[StandardResult, ...]
    conditions_note: str = ""

    def __iter__(self) -> Iterator[StandardResult]:
        return iter(self.results)

    def __len__(self) -> int:
        return len(self.results)

    def result(self, standard: str) -> StandardResult:
        """The result of the standard with id ``standard``."""
        for r in self.results:
            if r.standard == standard:
                return r
        raise KeyError(standard)

    @property
    def network_level(self) -> int | None:
        """Worst level over the scheme's standards (the access level the combination reaches).

        Claimed only when every standard of the scheme (:data:`~.limits.SCHEME_STANDARDS`) has a
        limit, every one assessed here passed, and the test conditions were not overridden;
        otherwise ``None`` (:attr:`network_level_note` says why).
        """
        return self._network()[0]

    @property
    def network_level_note(self) -> str:
        """Why :attr:`network_level` is what it is."""
        return self._network()[1]

    def _network(self) -> tuple[int | None, str]:
        if self.conditions_note:
            return None, "not claimed: test conditions overridden"
        own = set(SCHEME_STANDARDS[self.scheme])
        no_limit = sorted(s for s in own if (s, self.scheme) not in LIMITS)
        if no_limit:
            return None, (
                f"not claimed: the {self.scheme.value} scheme has no (verified) limit for "
                + ", ".join(no_limit)
            )
        levels = []
        for r in self.results:
            if r.standard not in own:
                continue
            if r.status is not Status.PASSED or r.level is None:
                return None, f"not claimed: {r.standard} is {r.status.value}"
            levels.append(r.level)
        missing = sorted(own - {r.standard for r in self.results})
        if not levels:
            return None, "not claimed: no standard of the scheme was judged"
        note = f"level {max(levels)} over {len(levels)} standards of the scheme"
        if missing:
            note += "; not in this assessment: " + ", ".join(missing)
        return max(levels), note

    def to_dict(self) -> dict[str, Any]:
        """JSON-able summary (no traces)."""
        return {
            "combination": self.combination.name,
            "source": self.combination.source,
            "scheme": self.scheme.value,
            "network_level": self.network_level,
            "network_level_note": self.network_level_note,
            "conditions_note": self.conditions_note,
            "results": [r.to_dict() for r in self.results],
        }


def _scheme(scheme: Scheme | str) -> Scheme:
    if isinstance(scheme, Scheme):
        return scheme
    try:
        return Scheme(str(scheme).lower())
    except ValueError:
        from roadtrain.errors import RoadtrainValidationError

        names = ", ".join(s.value for s in Scheme)
        raise RoadtrainValidationError("scheme", scheme, f"must be one of {names}") from None


def assess_standard(standard: Standard, assessment: Assessment) -> StandardResult:
    """Run one standard; a manoeuvre the combination cannot do gives "failed to complete"."""
    import time

    start = time.perf_counter()
    try:
        result = standard.run(assessment)
    except ManoeuvreFailed as exc:
        result = standard.info.failed_to_complete(assessment.scheme, str(exc))
    except RoadtrainError as exc:  # e.g. a model that cannot take this combination
        result = standard.info.failed_to_complete(assessment.scheme, f"{type(exc).__name__}: {exc}")
    changes: dict[str, Any] = {"elapsed": time.perf_counter() - start}
    reference = reference_limit(result.standard)
    if reference is not None and result.value is not None:
        met = reference.limit().level_reached(result.value) is not None
        changes["extra"] = {**result.extra, "rtac_reference_limit": reference.levels[0]}
        note = (
            f"RTAC reference {reference.comparison.value} {reference.levels[0]:g} "
            f"{reference.unit}: {'met' if met else 'not met'} (reported, not judged)"
        )
        changes["message"] = f"{result.message}; {note}" if result.message else note
    if assessment.conditions_note:
        changes["settings"] = {**result.settings, "conditions": assessment.conditions_note}
        changes["message"] = (
            f"{assessment.conditions_note}. {changes.get('message', result.message)}"
        )
    return dataclasses.replace(result, **changes)


def assess(
    combination: Combination,
    scheme: Scheme | str = Scheme.NTC,
    *,
    speed: float | None = None,
    standards: Sequence[str] | None = None,
    progress: Callable[[Standard, StandardResult], None] | None = None,
    override_conditions: bool = False,
    low_speed_model: LowSpeedModel = LowSpeedModel.TYRE,
    speed_offset: float = 0.0,
) -> AssessmentReport:
    """Assess ``combination`` against every standard (or the ids in ``standards``).

    Parameters
    ----------
    combination
        The combination.
    scheme
        ``"ntc"`` or ``"sweden"`` (or a :class:`Scheme`).
    speed
        Optional high-speed test speed [m/s]; must be a test speed of the scheme unless
        ``override_conditions`` (:func:`roadtrain.pbs.conditions.check_speed`).
    standards
        Ids to run (default: all of :data:`STANDARDS`).
    progress
        Called after each standard with the standard and its result.
    override_conditions
        Accept a speed outside the test conditions (every result and the report say so).
    low_speed_model
        Model of the low-speed standards (tyre model at 1 km/h, or kinematic).
    speed_offset
        Deviation of every test speed within the tolerance [m/s] (sensitivity testing).

    Raises
    ------
    RoadtrainValidationError
        For a speed outside the test conditions (unless overridden) or one never accepted.

    Returns
    -------
    AssessmentReport
        The results, in :data:`STANDARDS` order.
    """
    ctx = Assessment(
        combination,
        _scheme(scheme),
        speed,
        override_conditions=override_conditions,
        low_speed_model=low_speed_model,
        speed_offset=speed_offset,
    )
    chosen = [s for s in STANDARDS if standards is None or s.info.standard in standards]
    results = []
    from roadtrain.pbs.batch import single_blas_thread

    with single_blas_thread():  # small dense algebra only: threads cost more than they give
        for standard in chosen:
            result = assess_standard(standard, ctx)
            results.append(result)
            if progress is not None:
                progress(standard, result)
    return AssessmentReport(combination, ctx.scheme, tuple(results), ctx.conditions_note)

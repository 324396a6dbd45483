"""What every performance-based standard shares: schemes, levels, limits and the result object.

The limit values, their clauses and provenance live in :mod:`roadtrain.pbs.limits` (checked
against ``tests/reference/pbs/limits.json``; provenance in ``tests/reference/pbs/PROVENANCE.md``).
"""

from __future__ import annotations

import dataclasses
import enum
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, NotRequired, TypedDict, Unpack

from roadtrain.errors import RoadtrainError
from roadtrain.quantities import quantity

__all__ = [
    "Comparison",
    "Limit",
    "ManoeuvreFailed",
    "RECALLED",
    "Scheme",
    "StandardInfo",
    "StandardResult",
    "Status",
    "failed_to_complete",
    "judge",
    "not_assessed",
    "ResultIdentity",
    "timed",
]

#: Tag of a number recalled, not read in its document (kept for callers; see :mod:`.limits`).
RECALLED = "recalled, digest 3.3 (tests/reference/pbs/PROVENANCE.md), unverified"


class Scheme(enum.Enum):
    """Which set of rules: the Australian NTC PBS scheme or the Swedish HCT / OpenPBS variant."""

    NTC = "ntc"
    SWEDEN = "sweden"


class Status(enum.Enum):
    """Outcome of one standard."""

    PASSED = "passed"
    FAILED = "failed"
    #: A value was computed but the scheme gives no limit (or it depends on a missing value).
    REPORTED = "reported"
    #: The standard could not be evaluated (missing model or parameters); no number is given.
    NOT_ASSESSED = "not assessed"
    #: The combination could not perform the manoeuvre (diverged, cannot reach the speed).
    FAILED_TO_COMPLETE = "failed to complete"


class Comparison(enum.Enum):
    """Direction of a limit: the value must be at most / at least the limit."""

    AT_MOST = "<="
    AT_LEAST = ">="


@dataclass(frozen=True, slots=True, kw_only=True)
class Limit:
    """The pass limits of one standard in one scheme.

    Parameters
    ----------
    comparison
        ``AT_MOST`` (value <= limit) or ``AT_LEAST``.
    levels
        Limit per network access level, level 1 (general access, the most demanding limit)
        first; a single value applies to every level.
    source
        Citation and provenance tag of the numbers (the limit table's rows,
        :class:`roadtrain.pbs.limits.RuleLimit`, derive it from their document and clause).
    """

    comparison: Comparison
    levels: tuple[float, ...]
    source: str = ""

    def level_reached(self, value: float) -> int | None:
        """Best (lowest-numbered) level whose limit ``value`` meets, or ``None``."""
        for level, limit in enumerate(self.levels, start=1):
            ok = value <= limit if self.comparison is Comparison.AT_MOST else value >= limit
            if ok:
                return level
        return None


@dataclass(frozen=True, slots=True, kw_only=True)
class StandardResult:
    """The result of one standard: value, level, pass/fail, trace and the settings used.

    Attributes
    ----------
    standard
        Short id of the standard (``"rearward-amplification"``).
    name
        Human-readable name.
    manoeuvre
        Versioned id of the manoeuvre that produced the value.
    scheme
        Scheme whose limits were applied.
    status
        Passed, failed, reported (no limit), not assessed or failed to complete.
    value
        The metric, or ``None`` when not assessed / failed to complete (never a made-up number).
    unit
        Unit of ``value`` (``"-"``, ``"m"``, ``"%"``, ``"s"``, ``"km/h"``, ``"g"``).
    level
        Best level met, or ``None``.
    limit
        The limits applied (``None`` if the scheme gives none).
    message
        Why not assessed / failed, or a short note on how the value was obtained.
    settings
        Manoeuvre settings actually used (speed, amplitude, frequency, reference point ...).
    extra
        Secondary numbers (e.g. the yaw-rate form of RA, the linear-model damping).
    citation
        Definition and clause the metric follows.
    trace
        The simulation result(s) the value came from, by name.
    elapsed
        Wall time spent on this standard [s].
    """

    standard: str
    name: str
    manoeuvre: str
    scheme: Scheme
    status: Status
    value: float | None
    unit: str
    level: int | None = None
    limit: Limit | None = None
    message: str = ""
    settings: Mapping[str, Any] = field(default_factory=dict)
    extra: Mapping[str, float] = field(default_factory=dict)
    citation: str = ""
    trace: Mapping[str, Any] = field(default_factory=dict)
    elapsed: float = quantity("s", default=0.0)

    def __reduce__(self) -> tuple[Any, tuple[dict[str, Any]]]:
        """Pickle with the read-only mappings as plain dicts (a result crosses processes:
        campaigns, the demo's concurrent PBS stage); unpickling makes them read-only again."""
        state = {name: getattr(self, name) for name in self.__dataclass_fields__}
        for name in ("settings", "extra", "trace"):
            state[name] = dict(state[name])
        return (_standard_result, (state,))

    @property
    def passed(self) -> bool | None:
        """True/False when judged against a limit, else ``None``."""
        if self.status is Status.PASSED:
            return True
        if self.status in (Status.FAILED, Status.FAILED_TO_COMPLETE):
            return False
        return None

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able summary (no traces)."""
        return {
            "standard": self.standard,
            "name": self.name,
            "manoeuvre": self.manoeuvre,
            "scheme": self.scheme.value,
            "status": self.status.value,
            "value": _plain(self.value),
            "unit": self.unit,
            "level": self.level,
            "passed": self.passed,
            "limit": None
            if self.limit is None
            else {
                "comparison": self.limit.comparison.value,
                "levels": list(self.limit.levels),
                "source": self.limit.source,
            },
            "message": self.message,
            "settings": {k: _plain(v) for k, v in self.settings.items()},
            "extra": {k: _plain(v) for k, v in self.extra.items()},
            "citation": self.citation,
            "elapsed_s": self.elapsed,
        }


def _plain(value: Any) -> Any:
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, bool | int | str) or value is None:
        return value
    try:
        number = float(value)
    except (TypeError, ValueError):
        return str(value)
    return number if math.isfinite(number) else None


def judge(
    *,
    standard: str,
    name: str,
    manoeuvre: str,
    scheme: Scheme,
    value: float,
    unit: str,
    limit: Limit | None,
    citation: str,
    settings: Mapping[str, Any] | None = None,
    extra: Mapping[str, float] | None = None,
    trace: Mapping[str, Any] | None = None,
    message: str = "",
) -> StandardResult:
    """A result for a computed ``value``: level and pass/fail from ``limit`` (if any).

    A run in ``trace`` that left its model's validity range (:mod:`roadtrain.sim.validity`) is
    not rated: the result is "not assessed" with the ranges left, and no value.
    """
    left = [f"{k}: {v}" for k, r in (trace or {}).items() for v in getattr(r, "violations", ())]
    if left:
        return dataclasses.replace(
            not_assessed(
                standard=standard,
                name=name,
                manoeuvre=manoeuvre,
                scheme=scheme,
                unit=unit,
                why="not rated, the run left the model's validity range: " + "; ".join(left),
                citation=citation,
                limit=limit,
            ),
            trace=MappingProxyType(dict(trace or {})),
        )
    level = None if limit is None else limit.level_reached(value)
    if limit is None:
        status = Status.REPORTED
    else:
        status = Status.PASSED if level is not None else Status.FAILED
    return StandardResult(
        standard=standard,
        name=name,
        manoeuvre=manoeuvre,
        scheme=scheme,
        status=status,
        value=float(value),
        unit=unit,
        level=level,
        limit=limit,
        message=message,
        settings=MappingProxyType(dict(settings or {})),
        extra=MappingProxyType(dict(extra or {})),
        citation=citation,
        trace=MappingProxyType(dict(trace or {})),
    )


class ResultIdentity(TypedDict):
    """Which result a :func:`not_assessed` or :func:`failed_to_complete` result is: the
    :class:`StandardResult` fields of the same names (``citation`` and ``limit`` optional)."""

    standard: str
    name: str
    manoeuvre: str
    scheme: Scheme
    unit: str
    citation: NotRequired[str]
    limit: NotRequired[Limit | None]


def not_assessed(*, why: str, **identity: Unpack[ResultIdentity]) -> StandardResult:
    """A "not assessed: why" result (no value)."""
    return StandardResult(status=Status.NOT_ASSESSED, value=None, message=why, **identity)


def failed_to_complete(
    *,
    why: str,
    trace: Mapping[str, Any] | None = None,
    settings: Mapping[str, Any] | None = None,
    **identity: Unpack[ResultIdentity],
) -> StandardResult:
    """A "failed to complete: why" result (no value; counts as not passed)."""
    return StandardResult(
        status=Status.FAILED_TO_COMPLETE,
        value=None,
        message=f"failed to complete: {why}",
        settings=MappingProxyType(dict(settings or {})),
        trace=MappingProxyType(dict(trace or {})),
        **identity,
    )


class ManoeuvreFailed(RoadtrainError):
    """The combination could not perform a manoeuvre (the reason is the message)."""


def timed(function: Callable[[], StandardResult]) -> StandardResult:
    """Run ``function`` and store its wall time in the result."""
    import dataclasses

    start = time.perf_counter()
    result = function()
    return dataclasses.replace(result, elapsed=time.perf_counter() - start)


@dataclass(frozen=True, slots=True, kw_only=True)
class StandardInfo:
    """What identifies a standard: id, name, manoeuvre id, unit, citation and limits.

    Parameters
    ----------
    standard
        Short id (``"rearward-amplification"``).
    name
        Human-readable name.
    manoeuvre
        Versioned manoeuvre id.
    unit
        Unit of the value.
    citation
        Definition and clause followed.
    limits
        Limits per scheme (a scheme missing here has no limit for this standard).
    """

    standard: str
    name: str
    manoeuvre: str
    unit: str
    citation: str
    limits: Mapping[Scheme, Limit] = field(default_factory=dict)

    def limit(self, scheme: Scheme) -> Limit | None:
        """The limits of ``scheme`` or ``None``."""
        return self.limits.get(scheme)

    def judge(self, scheme: Scheme, value: float, **kwargs: Any) -> StandardResult:
        """:func:`judge` with this standard's identity and limits filled in."""
        limit = kwargs.pop("limit", self.limit(scheme))
        return judge(
            standard=self.standard,
            name=self.name,
            manoeuvre=self.manoeuvre,
            scheme=scheme,
            value=value,
            unit=self.unit,
            limit=limit,
            citation=self.citation,
            **kwargs,
        )

    def identity(self, scheme: Scheme) -> ResultIdentity:
        """This standard's identity under ``scheme`` (its limit there, if any)."""
        return ResultIdentity(
            standard=self.standard,
            name=self.name,
            manoeuvre=self.manoeuvre,
            scheme=scheme,
            unit=self.unit,
            citation=self.citation,
            limit=self.limit(scheme),
        )

    def not_assessed(self, scheme: Scheme, why: str) -> StandardResult:
        """:func:`not_assessed` with this standard's identity filled in."""
        return not_assessed(why=why, **self.identity(scheme))

    def failed_to_complete(self, scheme: Scheme, why: str, **kwargs: Any) -> StandardResult:
        """:func:`failed_to_complete` with this standard's identity filled in."""
        return failed_to_complete(why=why, **kwargs, **self.identity(scheme))


def _standard_result(state: dict[str, Any]) -> StandardResult:
    """Rebuild a pickled :class:`StandardResult` (read-only mappings restored)."""
    for name in ("settings", "extra", "trace"):
        state[name] = MappingProxyType(dict(state[name]))
    return StandardResult(**state)

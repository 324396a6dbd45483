"""The limit table: every pass limit per scheme with its clause, provenance and test conditions.

Sources (full provenance note: ``tests/reference/pbs/PROVENANCE.md`` in the repository):

* **NTC** -- National Transport Commission, *Performance Based Standards Scheme - The Standards and
  Vehicle Assessment Rules*, as at 10 November 2008 (made 30 July 2007, approved by the ATC
  3 October 2007, amendments consented 7 November 2008). Located (public copies at 1library.net
  and scribd.com, 180 pages); the title page and the contents (Part 2 Rules for assessors,
  clauses 4-20, incl. clauses 11-15 on parameter sensitivity testing) were read. The pages of the
  individual standards could **not** be read from the stored copies, so every NTC number below
  keeps the tag ``recalled`` (it comes from the project's literature digest, section 3.3) and
  names the standard it belongs to in that document; the NHVR summary page (nhvr.gov.au, "PBS
  vehicle standards") confirms the list and the definitions of the standards, not the numbers.
* **Sweden** -- the proposal of the project "Performance Based Standards for High Capacity
  Transports in Sweden" (Kharrazi, Aurell, Sadeghi Kati, Jacobson, Froejd, Asp, HVTT13 2014; VTI
  report 859A, the review). Only the abstracts were found; **no Swedish limit value could be
  verified**. The Swedish scheme therefore judges no standard except stopping distance, whose
  limit is the ECE R13 type-0 figure (recalled) that applies to every N3 vehicle.
* **RTAC** -- Roads and Transportation Association of Canada, Vehicle Weights and Dimensions
  Study (1986) measures (recalled, digest 3.3). Reported beside NTC/Swedish values as reference
  figures, never counted in another scheme's levels.

:data:`LIMITS` is written here by hand; ``tests/unit/pbs/test_pbs_limits.py`` checks it against the
copy with provenance in ``tests/reference/pbs/limits.json``.
"""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

from roadtrain.pbs.common import Comparison, Limit, Scheme, StandardInfo

__all__ = [
    "LIMITS",
    "NTC_DOCUMENT",
    "PROVENANCE_FILE",
    "REFERENCE",
    "SCHEME_STANDARDS",
    "SWEDISH_DOCUMENT",
    "Provenance",
    "RuleLimit",
    "citation",
    "limits_for",
    "reference_limit",
    "standard_info",
]

#: Where the provenance of every number is written down (path in the repository).
PROVENANCE_FILE = "tests/reference/pbs/PROVENANCE.md"
NTC_DOCUMENT = (
    "NTC, Performance Based Standards Scheme - The Standards and Vehicle Assessment Rules, "
    "as at 10 November 2008"
)
SWEDISH_DOCUMENT = (
    "Kharrazi et al., Towards Performance Based Standards in Sweden, HVTT13 2014 "
    "(project 'PBS for HCT in Sweden'; VTI report 859A)"
)
RTAC_DOCUMENT = "RTAC Vehicle Weights and Dimensions Study, 1986 (performance measures)"
ECE_R13 = "UN ECE Regulation 13, Annex 4, type-0 test, category N3"


class Provenance(enum.Enum):
    """How far a number has been checked against its document."""

    #: Read in the cited document.
    VERIFIED = "verified"
    #: Document located, the number not readable there: recalled (digest 3.3), to be confirmed.
    RECALLED = "recalled, document located, clause text not read"


@dataclass(frozen=True, slots=True, kw_only=True)
class RuleLimit(Limit):
    """One row of the limit table: a :class:`~roadtrain.pbs.common.Limit` (comparison, levels,
    :meth:`~roadtrain.pbs.common.Limit.level_reached`) with where it comes from; its
    ``source`` is the one-line citation with provenance, derived from the fields below.

    Parameters
    ----------
    comparison
        Direction of the limit.
    levels
        Limit per network access level, level 1 first (one value: every level).
    standard
        Standard id.
    scheme
        Scheme label (``"ntc"``, ``"sweden"`` or ``"rtac"``).
    unit
        Unit of the levels.
    document
        Document the limit is taken from.
    clause
        Clause / standard within that document.
    provenance
        Verified or recalled.
    """

    standard: str
    scheme: str
    unit: str
    document: str
    clause: str
    provenance: Provenance

    def __post_init__(self) -> None:
        citation = (
            f"{self.document}, {self.clause} ({self.provenance.value}; see {PROVENANCE_FILE})"
        )
        object.__setattr__(self, "source", citation)

    def limit(self) -> Limit:
        """The plain :class:`~roadtrain.pbs.common.Limit` of this row (what results carry)."""
        return Limit(comparison=self.comparison, levels=self.levels, source=self.source)


_R = Provenance.RECALLED
_LE, _GE = Comparison.AT_MOST, Comparison.AT_LEAST


def _ntc(standard: str, comparison: Comparison, levels: tuple[float, ...], unit: str) -> RuleLimit:
    return RuleLimit(
        standard=standard,
        scheme="ntc",
        comparison=comparison,
        levels=levels,
        unit=unit,
        document=NTC_DOCUMENT,
        clause=f"the Standards, '{_NTC_NAMES[standard]}' performance standard",
        provenance=_R,
    )


_NTC_NAMES = {
    "startability": "Startability",
    "gradeability-a": "Gradeability (A: maintain motion)",
    "gradeability-b": "Gradeability (B: speed on 1 % grade)",
    "acceleration-capability": "Acceleration capability",
    "tracking-ability-straight-path": "Tracking ability on a straight path",
    "low-speed-swept-path": "Low speed swept path",
    "frontal-swing": "Frontal swing",
    "tail-swing": "Tail swing",
    "steer-tyre-friction-demand": "Steer tyre friction demand",
    "static-rollover-threshold": "Static rollover threshold",
    "rearward-amplification": "Rearward amplification",
    "high-speed-transient-offtracking": "High speed transient offtracking",
    "yaw-damping": "Yaw damping coefficient",
}

#: Every scheme limit, keyed by (standard, scheme). RA's NTC entry is the factor on SRT_rrcu.
LIMITS: Mapping[tuple[str, Scheme], RuleLimit] = MappingProxyType(
    {
        (r.standard, Scheme.NTC): r
        for r in (
            _ntc("startability", _GE, (15.0, 12.0, 10.0, 5.0), "%"),
            _ntc("gradeability-a", _GE, (20.0, 15.0, 12.0, 8.0), "%"),
            _ntc("gradeability-b", _GE, (80.0, 70.0, 70.0, 60.0), "km/h"),
            _ntc("acceleration-capability", _LE, (20.0, 23.0, 26.0, 29.0), "s"),
            _ntc("tracking-ability-straight-path", _LE, (2.9, 3.0, 3.1, 3.3), "m"),
            _ntc("low-speed-swept-path", _LE, (7.4, 8.7, 10.6, 13.7), "m"),
            _ntc("frontal-swing", _LE, (0.7,), "m"),
            _ntc("tail-swing", _LE, (0.30, 0.35, 0.35, 0.50), "m"),
            _ntc("steer-tyre-friction-demand", _LE, (80.0,), "%"),
            _ntc("static-rollover-threshold", _GE, (0.35,), "g"),
            _ntc("rearward-amplification", _LE, (5.7,), "x SRT_rrcu"),
            _ntc("high-speed-transient-offtracking", _LE, (0.6, 0.8, 1.0, 1.2), "m"),
            _ntc("yaw-damping", _GE, (0.15,), "-"),
        )
    }
    | {
        ("stopping-distance", scheme): RuleLimit(
            standard="stopping-distance",
            scheme=scheme.value,
            comparison=_LE,
            levels=(0.15 * 60.0 + 60.0**2 / 130.0,),
            unit="m",
            document=ECE_R13,
            clause="type-0 stopping distance s <= 0.15 v + v^2/130 at v = 60 km/h",
            provenance=_R,
        )
        for scheme in (Scheme.NTC, Scheme.SWEDEN)
    }
)

#: RTAC measures: reference figures reported beside the value, never part of a scheme's levels.
REFERENCE: Mapping[str, RuleLimit] = MappingProxyType(
    {
        r.standard: r
        for r in (
            RuleLimit(
                standard="load-transfer-ratio",
                scheme="rtac",
                comparison=_LE,
                levels=(0.6,),
                unit="-",
                document=RTAC_DOCUMENT,
                clause="load transfer ratio",
                provenance=_R,
            ),
            RuleLimit(
                standard="high-speed-steady-offtracking",
                scheme="rtac",
                comparison=_LE,
                levels=(0.46,),
                unit="m",
                document=RTAC_DOCUMENT,
                clause="high-speed offtracking, R = 393 m at 100 km/h",
                provenance=_R,
            ),
        )
    }
)

#: The standards each scheme consists of (the network level needs a limit for every one).
SCHEME_STANDARDS: Mapping[Scheme, tuple[str, ...]] = MappingProxyType(
    {
        Scheme.NTC: (*_NTC_NAMES, "stopping-distance"),
        # The Swedish proposal's candidate measures (thesis section 4.4, from [24]).
        Scheme.SWEDEN: (
            "startability",
            "gradeability-b",
            "acceleration-capability",
            "stopping-distance",
            "downgrade-holding",
            "rearward-amplification",
            "low-speed-swept-path",
            "high-speed-transient-offtracking",
            "high-speed-steady-offtracking",
            "yaw-damping",
            "straight-line-offtracking",
            "lateral-clearance-time",
            "static-rollover-threshold",
            "deceleration-in-turn",
        ),
    }
)


def limits_for(standard: str) -> dict[Scheme, Limit]:
    """The :class:`Limit` of ``standard`` per scheme that has one (RA excluded: see its module)."""
    return {
        scheme: row.limit()
        for (name, scheme), row in LIMITS.items()
        if name == standard and row.unit != "x SRT_rrcu"
    }


def reference_limit(standard: str) -> RuleLimit | None:
    """The RTAC reference measure of ``standard``, if any."""
    return REFERENCE.get(standard)


def citation(standard: str) -> str:
    """The clause citation of ``standard`` for every scheme that has a limit for it."""
    parts = [
        f"{scheme.value.upper()}: {row.document}, {row.clause} ({row.provenance.value})"
        for (name, scheme), row in LIMITS.items()
        if name == standard
    ]
    ref = REFERENCE.get(standard)
    if ref is not None:
        parts.append(f"RTAC reference (not judged): {ref.document}, {ref.clause}")
    if not parts:
        parts.append("no limit in any scheme")
    return "; ".join(parts) + f"; provenance: {PROVENANCE_FILE}"


def standard_info(
    *, standard: str, name: str, manoeuvre: str, unit: str, method: str | None = None
) -> StandardInfo:
    """The :class:`StandardInfo` of a standard with limits in this table: its limits per
    scheme (:func:`limits_for`) and its clause citation (:func:`citation`), followed by
    ``"; " + method`` when ``method`` is given."""
    cited = citation(standard) if method is None else citation(standard) + "; " + method
    return StandardInfo(
        standard=standard,
        name=name,
        manoeuvre=manoeuvre,
        unit=unit,
        citation=cited,
        limits=limits_for(standard),
    )

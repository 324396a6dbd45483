"""Parameter sensitivity testing (NTC Rules, Part 2, clauses 11-15: sensitivity testing of the
vehicle design features and of the operating factors, and the ranking of risk-sensitive
parameters; provenance ``tests/reference/pbs/PROVENANCE.md``).

The risk-sensitive parameters varied (:func:`variants`), each up and down by the step sizes given:

* payload: the mass and yaw inertia of every towed unit scaled (operating factor);
* payload CoG height: the CoG height of every towed unit scaled (operating factor);
* tyre cornering stiffness: the cornering coefficient of every linear tyre scaled (design);
* coupling positions: each coupling's hitch moved fore/aft (design feature);
* test speed: within the tolerance of the scheme's test speeds (:mod:`.conditions`).

Every variant is assessed against the chosen standards; the result reports, per standard, the
nominal and the **worst** level and value and the parameter variation that sets it (ranking: a
failed or not-completed standard is worse than any level, then the higher level, then the value
further on the failing side of the limit).

Runs: all variants are assessed as one batch (:func:`roadtrain.pbs.batch.assess_batch`: the
low-speed turns of all variants marched in lock-step, runs shared between variants of identical
models, one BLAS thread); a test checks that the worst case reported equals a
brute-force loop over :func:`roadtrain.pbs.assess` for the same variants. Through the campaign
layer (:func:`roadtrain.campaign.sensitivity.run_sensitivity`, used by ``roadtrain pbs
--sensitivity``) the same batch is split into runs that resume and record failures; a variant is
then named by its parameters (:func:`build_variant`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

from roadtrain.errors import RoadtrainError
from roadtrain.pbs.common import Comparison, Scheme, StandardResult, Status
from roadtrain.pbs.conditions import SPEED_TOLERANCE
from roadtrain.quantities import quantity
from roadtrain.tyre import LinearTyre
from roadtrain.vehicle import Combination, UnitKind
from roadtrain.vehicle.unit import PRIME_MOVERS

__all__ = [
    "DEFAULT_STANDARDS",
    "PARAMETERS",
    "SensitivityReport",
    "StandardSensitivity",
    "Variant",
    "build_variant",
    "rank_key",
    "sensitivity",
    "summarise",
    "variant_specs",
    "variants",
    "worst",
]

#: Standards assessed in the sensitivity test by default (lateral, where the parameters act).
DEFAULT_STANDARDS = (
    "rearward-amplification",
    "high-speed-transient-offtracking",
    "yaw-damping",
    "low-speed-swept-path",
    "tail-swing",
    "frontal-swing",
)


@dataclass(frozen=True, slots=True, kw_only=True)
class Variant:
    """One parameter variation: its label, the varied combination and test speed.

    Parameters
    ----------
    parameter
        Which risk-sensitive parameter (``"payload"``, ``"cog-height"``, ...).
    label
        Human-readable variation (``"payload +10 %"``).
    combination
        The varied combination.
    speed_offset
        Deviation of every high-speed test speed, within the tolerance [m/s].
    """

    parameter: str
    label: str
    combination: Combination
    speed_offset: float = quantity("m/s", default=0.0)


def _towed(kind: UnitKind) -> bool:
    return kind not in PRIME_MOVERS


def _scale_units(c: Combination, label: str, **fields: float) -> Combination:
    units = tuple(
        dataclasses.replace(u, **{k: getattr(u, k) * f for k, f in fields.items()})
        if _towed(u.kind)
        else u
        for u in c.units
    )
    return dataclasses.replace(c, units=units, name=f"{c.name} [{label}]")


def _scale_tyres(c: Combination, factor: float, label: str) -> Combination:
    units = []
    for u in c.units:
        axles = tuple(
            dataclasses.replace(
                a,
                tyre=dataclasses.replace(
                    a.tyre, cornering_coefficient=a.tyre.cornering_coefficient * factor
                ),
            )
            if isinstance(a.tyre, LinearTyre)
            else a
            for a in u.axles
        )
        units.append(dataclasses.replace(u, axles=axles))
    return dataclasses.replace(c, units=tuple(units), name=f"{c.name} [{label}]")


def build_variant(
    combination: Combination, parameter: str, step: float = 0.0, coupling: int = -1
) -> Variant:
    """The variant of ``combination`` named by its parameter and step.

    Parameters
    ----------
    combination
        The nominal combination.
    parameter
        ``"nominal"``, ``"payload"``, ``"cog-height"``, ``"cornering-stiffness"`` (relative
        ``step``, -0.1 = -10 %), ``"coupling-position"`` (hitch of ``coupling`` moved by ``step``
        [m]) or ``"speed"`` (``step`` as a fraction of the tolerance, within [-1, 1]).
    step
        The step (see ``parameter``).
    coupling
        Coupling index of a coupling-position variant.

    Raises
    ------
    RoadtrainValidationError
        For an unknown parameter, a coupling that does not exist or a speed step outside the
        tolerance; a varied combination that is invalid raises its own validation error.
    """
    from roadtrain.errors import RoadtrainValidationError

    step = float(step)
    if parameter == "nominal":
        return Variant(parameter="nominal", label="nominal", combination=combination)
    if parameter in ("payload", "cog-height", "cornering-stiffness"):
        pct = f"{step * 100:+g} %"
        f = 1.0 + step
        if parameter == "payload":
            label = f"payload {pct}"
            varied = _scale_units(combination, label, mass=f, yaw_inertia=f)
        elif parameter == "cog-height":
            label = f"CoG height {pct}"
            varied = _scale_units(combination, label, cog_height=f)
        else:
            label = f"cornering stiffness {pct}"
            varied = _scale_tyres(combination, f, label)
        return Variant(parameter=parameter, label=label, combination=varied)
    if parameter == "coupling-position":
        if not 0 <= coupling < len(combination.couplings):
            raise RoadtrainValidationError(
                "coupling",
                coupling,
                f"must be a coupling index 0..{len(combination.couplings) - 1}",
            )
        label = f"coupling {coupling} hitch {step:+g} m"
        varied = dataclasses.replace(
            combination,
            couplings=tuple(
                dataclasses.replace(c, towing_x=c.towing_x + step) if k == coupling else c
                for k, c in enumerate(combination.couplings)
            ),
            name=f"{combination.name} [{label}]",
        )
        return Variant(parameter=parameter, label=label, combination=varied)
    if parameter == "speed":
        if not abs(step) <= 1.0:
            raise RoadtrainValidationError("step", step, "a speed step must be within [-1, 1]")
        return Variant(
            parameter="speed",
            label=f"test speeds {step * SPEED_TOLERANCE * 3.6:+g} km/h",
            combination=combination,
            speed_offset=step * SPEED_TOLERANCE,
        )
    raise RoadtrainValidationError("parameter", parameter, f"must be one of {list(PARAMETERS)}")


#: The risk-sensitive parameters :func:`build_variant` varies.
PARAMETERS = (
    "nominal",
    "payload",
    "cog-height",
    "cornering-stiffness",
    "coupling-position",
    "speed",
)


def variant_specs(
    combination: Combination,
    *,
    steps: Sequence[float] = (-0.1, 0.1),
    coupling_shift: Sequence[float] = (-0.1, 0.1),
    speed_steps: Sequence[float] = (-1.0, 1.0),
) -> list[tuple[str, float, int]]:
    """``(parameter, step, coupling)`` of every variant :func:`variants` builds (nominal first)."""
    out: list[tuple[str, float, int]] = [("nominal", 0.0, -1)]
    for s in steps:
        out += [("payload", s, -1), ("cog-height", s, -1), ("cornering-stiffness", s, -1)]
    for j in range(len(combination.couplings)):
        out += [("coupling-position", d, j) for d in coupling_shift]
    out += [("speed", s, -1) for s in speed_steps if abs(s) <= 1.0]
    return out


def variants(
    combination: Combination,
    scheme: Scheme = Scheme.NTC,
    *,
    steps: Sequence[float] = (-0.1, 0.1),
    coupling_shift: Sequence[float] = (-0.1, 0.1),
    speed_steps: Sequence[float] = (-1.0, 1.0),
) -> list[Variant]:
    """The variants of ``combination`` (nominal first).

    Parameters
    ----------
    combination
        The nominal combination.
    scheme
        Whose test speeds the speed variants deviate from (the tolerance is the same for both).
    steps
        Relative steps of payload, CoG height and cornering stiffness (-0.1 = -10 %).
    coupling_shift
        Fore/aft shifts of each hitch [m].
    speed_steps
        Speed deviations as fractions of the scheme's tolerance (within [-1, 1]).

    Returns
    -------
    list of Variant
        Variants that are valid combinations (an invalid one, e.g. a hitch moved off its body,
        is left out).
    """
    out = []
    specs = variant_specs(
        combination, steps=steps, coupling_shift=coupling_shift, speed_steps=speed_steps
    )
    for parameter, step, coupling in specs:
        try:
            out.append(build_variant(combination, parameter, step, coupling))
        except (RoadtrainError, ValueError):
            continue
    return out


def rank_key(result: StandardResult) -> tuple[int, float, float]:
    """Sort key, larger = worse: failed/not completed, then level, then value towards failing."""
    if result.status in (Status.FAILED, Status.FAILED_TO_COMPLETE):
        bad = 2
    elif result.status is Status.PASSED:
        bad = 1
    else:
        bad = 0
    level = float(result.level) if result.level is not None else 0.0
    value = result.value if result.value is not None else float("inf")
    if result.limit is not None and result.limit.comparison is Comparison.AT_LEAST:
        value = -value
    return bad, level, value


def worst(results: Sequence[tuple[str, StandardResult]]) -> tuple[str, StandardResult]:
    """The (label, result) ranked worst by :func:`rank_key` (first one on ties)."""
    best_index = 0
    for i, (_, r) in enumerate(results):
        if rank_key(r) > rank_key(results[best_index][1]):
            best_index = i
    return results[best_index]


@dataclass(frozen=True, slots=True)
class StandardSensitivity:
    """Nominal and worst result of one standard over the variants."""

    standard: str
    nominal: StandardResult
    worst: StandardResult
    worst_variant: str
    worst_parameter: str


@dataclass(frozen=True, slots=True)
class SensitivityReport:
    """Per standard: nominal, worst and the variant that sets the worst."""

    combination: Combination
    scheme: Scheme
    variants: tuple[Variant, ...]
    standards: tuple[StandardSensitivity, ...]

    def to_dict(self) -> dict[str, object]:
        """JSON-able summary."""
        return {
            "combination": self.combination.name,
            "scheme": self.scheme.value,
            "n_variants": len(self.variants),
            "variants": [v.label for v in self.variants],
            "standards": [
                {
                    "standard": s.standard,
                    "nominal_value": s.nominal.value,
                    "nominal_level": s.nominal.level,
                    "nominal_status": s.nominal.status.value,
                    "worst_value": s.worst.value,
                    "worst_level": s.worst.level,
                    "worst_status": s.worst.status.value,
                    "worst_variant": s.worst_variant,
                    "worst_parameter": s.worst_parameter,
                }
                for s in self.standards
            ],
        }


def summarise(
    combination: Combination,
    scheme: Scheme,
    runs: Sequence[Variant],
    results: Sequence[Sequence[StandardResult]],
    standards: Sequence[str],
) -> SensitivityReport:
    """Nominal and worst per standard from the results of every variant (``results[k]`` are
    the results of ``runs[k]``; the nominal is the first variant)."""
    per_standard: dict[str, list[tuple[str, StandardResult]]] = {s: [] for s in standards}
    parameter_of = {v.label: v.parameter for v in runs}
    for v, variant_results in zip(runs, results, strict=True):
        for r in variant_results:
            if r.standard in per_standard:
                per_standard[r.standard].append((v.label, r))
    rows = []
    for name in standards:
        found = per_standard[name]
        if not found:
            continue
        label, worst_result = worst(found)
        rows.append(
            StandardSensitivity(
                standard=name,
                nominal=found[0][1],
                worst=worst_result,
                worst_variant=label,
                worst_parameter=parameter_of[label],
            )
        )
    return SensitivityReport(combination, scheme, tuple(runs), tuple(rows))


def sensitivity(
    combination: Combination,
    scheme: Scheme | str = Scheme.NTC,
    *,
    standards: Sequence[str] = DEFAULT_STANDARDS,
    variant_list: Sequence[Variant] | None = None,
) -> SensitivityReport:
    """Assess every variant (as one batch, in this process) and report the worst level per
    standard with its parameter.

    Parameters
    ----------
    combination
        The nominal combination.
    scheme
        ``"ntc"`` or ``"sweden"``.
    standards
        Standard ids assessed for every variant.
    variant_list
        Variants to use (default: :func:`variants` of ``combination``).

    Returns
    -------
    SensitivityReport
        Nominal and worst per standard.
    """
    from roadtrain.pbs import _scheme
    from roadtrain.pbs.batch import assess_batch

    chosen = _scheme(scheme)
    runs = list(variant_list) if variant_list is not None else variants(combination, chosen)
    reports = assess_batch(
        [(v.combination, v.speed_offset) for v in runs], chosen, standards=standards
    )
    return summarise(combination, chosen, runs, [r.results for r in reports], standards)

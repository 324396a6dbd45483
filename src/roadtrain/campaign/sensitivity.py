"""PBS parameter sensitivity testing through the campaign layer (``roadtrain pbs --sensitivity``).

The variants of :func:`roadtrain.pbs.sensitivity.variant_specs` become the runs of a
``pbs-sensitivity`` campaign (:mod:`roadtrain.campaign.runs`): the nominal combination is written
to ``<out>/nominal.yaml`` (its SHA-256 is a parameter of every run, so a resumed campaign never
mixes results of another parameter set), each run names its variant
(``parameter:step[:coupling]``), and the runner hands the runs to the executor in chunks, each
chunk assessed as one batch (:func:`roadtrain.pbs.batch.assess_batch`). Killed and restarted on
the same folder, the test resumes; a variant that cannot be built or assessed is recorded with
its error and does not stop the others. The worst level per standard with the parameter that
sets it is then :func:`roadtrain.pbs.sensitivity.summarise` of the recorded rows.
"""

from __future__ import annotations

import hashlib
import math
import tempfile
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from roadtrain.campaign.runner import Executor, Progress, run_campaign
from roadtrain.campaign.runs import RunKind
from roadtrain.campaign.spec import CampaignSpec
from roadtrain.pbs import STANDARDS, Comparison, Limit, Scheme, StandardResult, Status, _scheme
from roadtrain.pbs.sensitivity import (
    DEFAULT_STANDARDS,
    SensitivityReport,
    Variant,
    build_variant,
    summarise,
    variant_specs,
)
from roadtrain.vehicle import Combination

__all__ = ["result_from_row", "run_sensitivity", "variant_code"]


def variant_code(parameter: str, step: float, coupling: int) -> str:
    """The ``variant`` parameter of a run: ``parameter:step[:coupling]`` (step by ``repr``)."""
    code = f"{parameter}:{float(step)!r}"
    return f"{code}:{coupling}" if coupling >= 0 else code


def result_from_row(row: Mapping[str, Any], standard: str, scheme: Scheme) -> StandardResult:
    """The :class:`~roadtrain.pbs.StandardResult` of ``standard`` kept in a campaign row (value,
    level, status and limits; no traces)."""
    info = next(s.info for s in STANDARDS if s.info.standard == standard)
    value = float(row[f"{standard}:value"])
    level = int(row[f"{standard}:level"])
    comparison = str(row.get(f"{standard}:comparison", "") or "")
    limits = str(row.get(f"{standard}:limits", "") or "")
    limit = (
        Limit(
            comparison=Comparison(comparison),
            levels=tuple(float(x) for x in limits.split(",")),
            source="campaign row",
        )
        if comparison and limits
        else None
    )
    return StandardResult(
        standard=standard,
        name=info.name,
        manoeuvre=info.manoeuvre,
        scheme=scheme,
        status=Status(str(row[f"{standard}:status"])),
        value=None if math.isnan(value) else value,
        unit=info.unit,
        level=None if level < 0 else level,
        limit=limit,
        citation=info.citation,
    )


def run_sensitivity(
    combination: Combination,
    scheme: Scheme | str = Scheme.NTC,
    *,
    standards: Sequence[str] = DEFAULT_STANDARDS,
    out: str | Path | None = None,
    executor: Executor = Executor.LOCAL,
    workers: int | None = None,
    scheduler: str | None = None,
    batch_size: int | None = None,
    steps: Sequence[float] = (-0.1, 0.1),
    coupling_shift: Sequence[float] = (-0.1, 0.1),
    speed_steps: Sequence[float] = (-1.0, 1.0),
    progress: Callable[[Progress], None] | None = None,
) -> tuple[SensitivityReport, dict[str, str]]:
    """Run the sensitivity test of ``combination`` as a campaign; summarise the worst cases.

    Parameters
    ----------
    combination
        The nominal combination.
    scheme
        ``"ntc"`` or ``"sweden"``.
    standards
        Standard ids assessed for every variant.
    out
        Campaign folder (resumed if it holds part of this test); default a temporary folder.
    executor, workers, scheduler, batch_size
        As for :func:`~roadtrain.campaign.runner.run_campaign` (local pool by default).
    steps, coupling_shift, speed_steps
        As for :func:`roadtrain.pbs.sensitivity.variants`.
    progress
        Called after each recorded run.

    Returns
    -------
    (SensitivityReport, dict)
        The summary (variants whose run failed are left out of it) and the errors of the
        failed runs by variant label.
    """
    from roadtrain.parameter_sets.writer import save_combination

    chosen = _scheme(scheme)
    with tempfile.TemporaryDirectory(prefix="roadtrain-sensitivity-") as scratch:
        folder = Path(out) if out is not None else Path(scratch)
        folder.mkdir(parents=True, exist_ok=True)
        nominal = folder / "nominal.yaml"
        save_combination(combination, nominal)
        digest = hashlib.sha256(nominal.read_bytes()).hexdigest()
        specs = variant_specs(
            combination, steps=steps, coupling_shift=coupling_shift, speed_steps=speed_steps
        )
        spec = CampaignSpec(
            name=f"pbs-sensitivity {combination.name}",
            run=RunKind.PBS_SENSITIVITY.value,
            fixed={
                "combination": str(nominal),
                "combination_digest": digest,
                "scheme": chosen.value,
                "standards": ",".join(standards),
            },
            axes={"variant": tuple(variant_code(*s) for s in specs)},
        )
        result = run_campaign(
            spec,
            folder / "runs",
            executor=executor,
            workers=workers,
            scheduler=scheduler,
            batch_size=batch_size,
            progress=progress,
        )
        rows: list[dict[str, Any]] = result.table.to_dict("records")  # type: ignore[assignment]
    runs: list[Variant] = []
    results: list[list[StandardResult]] = []
    errors: dict[str, str] = {}
    for (parameter, step, coupling), row in zip(specs, rows, strict=True):
        if row["status"] != "ok":
            errors[variant_code(parameter, step, coupling)] = str(row["error"])
            continue
        runs.append(build_variant(combination, parameter, step, coupling))
        results.append([result_from_row(row, s, chosen) for s in standards])
    return summarise(combination, chosen, runs, results, standards), errors

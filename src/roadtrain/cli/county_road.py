"""``roadtrain drive county-road --strategy driver|mpc``: the automated county-road drive of
thesis papers 1-2 (:func:`roadtrain.automation.county_road.drive_county_road`), registered in
:data:`roadtrain.cli.drive.EXTERNAL_SCENARIOS`. No logic here: call, write, summarise."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

__all__ = ["county_road_drive"]


def county_road_drive(
    combination: str, strategy: str, out: Path, mpc_solver: str = "ipopt"
) -> dict[str, Any]:
    """Drive county road seed 0 with ``strategy``; write ``county_road_<strategy>.json`` and the
    comparison table (markdown) to ``out``; return the summary printed by the command.
    ``mpc_solver`` (``ipopt`` or ``rti``) is how the MPC strategy solves each step."""
    from roadtrain.automation.county_road import Strategy, comparison_table, drive_county_road
    from roadtrain.errors import RoadtrainValidationError
    from roadtrain.files import write_json_atomic, write_text_atomic
    from roadtrain.ocp.mpc import MpcSolver

    try:
        solver = MpcSolver(mpc_solver)
    except ValueError:
        raise RoadtrainValidationError(
            "mpc_solver", mpc_solver, "must be one of " + ", ".join(m.value for m in MpcSolver)
        ) from None
    drive = drive_county_road(Strategy(strategy), 0, combination=combination, mpc_solver=solver)
    summary = {
        "scenario": "county-road",
        "strategy": strategy,
        "mpc_solver": solver.value if strategy == "mpc" else None,
        "seed": drive.seed,
        "combination": combination,
        "metrics": dataclasses.asdict(drive.metrics),
    }
    out.mkdir(parents=True, exist_ok=True)
    write_json_atomic(out / f"county_road_{strategy}.json", summary)
    write_text_atomic(out / f"county_road_{strategy}.md", comparison_table([drive]) + "\n")
    return summary

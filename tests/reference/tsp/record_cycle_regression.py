"""Record the TSP regression reference (``cycle_regression_v2.json``).

Drives three ``random-highway-v2`` seeds for 3 s with the default configuration and records,
per cycle, the chosen manoeuvre and every candidate's least margin per constraint (and cost).
The shipped JSON was made with main's code at commit 21ca3fd (before the fused constraint
pass of the ``tspcons`` branch), by::

    PYTHONPATH=/work/main/src python tests/reference/tsp/record_cycle_regression.py

Run from the repository root; it overwrites the JSON beside this script.
"""

from __future__ import annotations

import json
import pathlib

from roadtrain.tsp.constraints import CONSTRAINTS
from roadtrain.tsp.scenarios import run, scenario

SEEDS = (3, 57, 379)
DURATION = 3.0


def record() -> dict[str, object]:
    """The reference: per seed the chosen manoeuvres and per-cycle candidate records."""
    out: dict[str, object] = {"seeds": list(SEEDS), "duration": DURATION, "runs": {}}
    runs: dict[str, object] = {}
    for seed in SEEDS:
        res = run(scenario(f"random-highway-v2-seed{seed}"), duration=DURATION)
        rows = []
        for rec in res.log:
            rows.append(
                {
                    "time": rec["time"],
                    "candidate": rec["candidate"],
                    "feasible": rec["feasible"],
                    "chosen": rec["chosen"],
                    "cost": rec["cost"],
                    **{f"margin_{k}": rec[f"margin_{k}"] for k in CONSTRAINTS},
                }
            )
        runs[str(seed)] = {"chosen": list(res.chosen), "log": rows}
    out["runs"] = runs
    return out


def dump(ref: dict[str, object]) -> str:
    """The reference as JSON text, one log row per line."""
    lines = ["{", f' "seeds": {json.dumps(ref["seeds"])},',
             f' "duration": {json.dumps(ref["duration"])},', ' "runs": {']  # fmt: skip
    runs = list(ref["runs"].items())  # type: ignore[attr-defined]
    for k, (seed, entry) in enumerate(runs):
        lines += [f"  {json.dumps(seed)}: {{", f'   "chosen": {json.dumps(entry["chosen"])},',
                  '   "log": [']  # fmt: skip
        rows = entry["log"]
        lines += ["    " + json.dumps(row) + ("," if j < len(rows) - 1 else "")
                  for j, row in enumerate(rows)]  # fmt: skip
        lines += ["   ]", "  }" + ("," if k < len(runs) - 1 else "")]
    return "\n".join(lines + [" }", "}"]) + "\n"


if __name__ == "__main__":
    path = pathlib.Path(__file__).with_name("cycle_regression_v2.json")
    path.write_text(dump(record()))
    print(f"wrote {path}")

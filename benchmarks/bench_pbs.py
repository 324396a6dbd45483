"""Benchmark: the full PBS assessment of the shipped A-double, and the sensitivity test.

Run ``python benchmarks/bench_pbs.py [--sensitivity]``. The first assessment compiles the numba
kernels and CasADi functions (warm-up); the figures printed are from the following runs (best of
3 and median). Targets (issue 10): the NTC standards of the A-double <= 0.5 s after warm-up;
sensitivity testing of >= 50 variants <= 10 s.
"""

from __future__ import annotations

import statistics
import sys
import time


def main() -> None:
    """Warm up, then time three assessments (every standard, and the NTC scheme's standards)."""
    from roadtrain import pbs
    from roadtrain.parameter_sets import load_combination
    from roadtrain.pbs.limits import SCHEME_STANDARDS

    combination = load_combination("a_double_6x4")
    ntc = [
        s.info.standard
        for s in pbs.STANDARDS
        if s.info.standard in SCHEME_STANDARDS[pbs.Scheme.NTC]
    ]
    start = time.perf_counter()
    pbs.assess(combination, "ntc")
    print(f"warm-up (compilation included): {time.perf_counter() - start:.2f} s")
    best: dict[str, float] = {}
    totals, ntc_totals = [], []
    for _ in range(3):
        start = time.perf_counter()
        report = pbs.assess(combination, "ntc")
        totals.append(time.perf_counter() - start)
        for r in report:
            best[r.standard] = min(best.get(r.standard, float("inf")), r.elapsed)
        start = time.perf_counter()
        pbs.assess(combination, "ntc", standards=ntc)
        ntc_totals.append(time.perf_counter() - start)
    for name, elapsed in best.items():
        print(f"  {name:40s} {elapsed * 1000:8.1f} ms")
    print(
        f"every standard after warm-up: best {min(totals):.3f} s, "
        f"median {statistics.median(totals):.3f} s"
    )
    print(
        f"NTC scheme's standards ({len(ntc)}): best {min(ntc_totals):.3f} s, "
        f"median {statistics.median(ntc_totals):.3f} s"
    )
    if "--sensitivity" in sys.argv:
        sensitivity_figures(combination)


def sensitivity_figures(combination: object, rounds: int = 2) -> None:
    """53 variants of the A-double: the batch in this process, the same through the campaign
    layer (serial and a local pool of 2), and a brute-force loop of ``assess()`` over 6 of them
    (per variant), interleaved round by round; medians printed."""
    import tempfile

    from roadtrain import pbs
    from roadtrain.campaign.runner import Executor
    from roadtrain.campaign.sensitivity import run_sensitivity
    from roadtrain.pbs.sensitivity import DEFAULT_STANDARDS, sensitivity, variants

    steps = [s / 100 for s in (-10, -8, -6, -4, -2, 2, 4, 6, 8, 10)]
    shifts = (-0.15, -0.1, -0.05, 0.05, 0.1, 0.15)
    speeds = (-1.0, -0.5, 0.5, 1.0)
    chosen = variants(combination, steps=steps, coupling_shift=shifts, speed_steps=speeds)  # type: ignore[arg-type]
    sensitivity(combination, "ntc", variant_list=chosen[:2])  # type: ignore[arg-type]
    figures: dict[str, list[float]] = {"batch": [], "serial": [], "pool": [], "loop": []}
    for _ in range(rounds):
        start = time.perf_counter()
        sensitivity(combination, "ntc", variant_list=chosen)  # type: ignore[arg-type]
        figures["batch"].append(time.perf_counter() - start)
        for key, executor in (("serial", Executor.SERIAL), ("pool", Executor.LOCAL)):
            with tempfile.TemporaryDirectory() as folder:
                start = time.perf_counter()
                run_sensitivity(
                    combination,  # type: ignore[arg-type]
                    "ntc",
                    out=folder,
                    executor=executor,
                    workers=2,
                    steps=steps,
                    coupling_shift=shifts,
                    speed_steps=speeds,
                )
                figures[key].append(time.perf_counter() - start)
        start = time.perf_counter()
        for v in chosen[1:7]:
            pbs.assess(
                v.combination, "ntc", speed_offset=v.speed_offset, standards=DEFAULT_STANDARDS
            )
        figures["loop"].append((time.perf_counter() - start) / 6 * len(chosen))
    n = len(chosen)
    med = {k: statistics.median(v) for k, v in figures.items()}
    print(f"sensitivity, {n} variants x {len(DEFAULT_STANDARDS)} standards (medians of {rounds}):")
    print(f"  one batch, this process            {med['batch']:7.2f} s (target <= 10 s)")
    print(f"  campaign, serial executor          {med['serial']:7.2f} s")
    print(f"  campaign, local pool of 2          {med['pool']:7.2f} s (process start included)")
    print(f"  assess() loop, scaled from 6 of {n}  {med['loop']:7.2f} s")
    print(f"  loop / batch                       {med['loop'] / med['batch']:7.2f}x")


if __name__ == "__main__":
    main()

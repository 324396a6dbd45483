"""Cold start of the demo's stages: CPU time and numba compilations on fresh caches.

The main job (``roadtrain demo``) on a fresh install spends most of its time compiling; this runs
each stage asked (default: the drive, the critical path) in a fresh process with empty compile
caches, and prints its wall and CPU time, the number of numba compilations, and the largest ones
(inclusive time, callees included). ``--prepared`` first runs the worker's head start
(:func:`roadtrain.campaign.demo.prepare_drive`) in another fresh process on the same caches
before the drive, and in the same process (untimed) before the PBS stage, as the demo's
worker does. CPU time is the figure to compare on a shared machine.

    python benchmarks/bench_demo_cold.py [drive|pbs|cornering ...] [--prepared] [--top N]
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile

_CHILD = """
import json, sys, time
from numba.core import event

records, stack = [], []


class Listener(event.Listener):
    def on_start(self, ev):
        stack.append(time.perf_counter())

    def on_end(self, ev):
        start = stack.pop()
        func = ev.data["dispatcher"].py_func
        records.append((f"{func.__module__}.{func.__qualname__}", time.perf_counter() - start,
                        len(stack)))


event.register("numba:compile", Listener())
from roadtrain.campaign.demo import DemoSettings, prepare_drive, run_stage

if len(sys.argv) > 2:  # a head start first, in this process (the demo's worker)
    prepare_drive(DemoSettings())
    records.clear()
wall, cpu = time.perf_counter(), time.process_time()
if sys.argv[1] == "prepare":
    prepare_drive(DemoSettings())
else:
    run_stage(sys.argv[1], DemoSettings())
print(json.dumps({"wall": time.perf_counter() - wall, "cpu": time.process_time() - cpu,
                  "compilations": len(records),
                  "top": sorted([r for r in records if r[2] == 0], key=lambda r: -r[1])}))
"""


def cold(stage: str, caches: str, after_head_start: bool = False) -> dict[str, object]:
    """Run ``stage`` in a fresh process on the compile caches under ``caches`` (after the
    worker's head start in the same process, untimed, if ``after_head_start``)."""
    env = dict(
        os.environ, ROADTRAIN_CACHE_DIR=f"{caches}/roadtrain", NUMBA_CACHE_DIR=f"{caches}/numba"
    )
    out = subprocess.run(
        [sys.executable, "-c", _CHILD, stage, *(["prepared"] if after_head_start else [])],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    result: dict[str, object] = json.loads(out.stdout.strip().splitlines()[-1])
    return result


def main() -> None:
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    top = int(sys.argv[sys.argv.index("--top") + 1]) if "--top" in sys.argv else 8
    args = [a for a in args if not a.isdigit()] or ["drive"]
    print(f"demo stages on fresh compile caches (load average {os.getloadavg()[0]:.1f})")
    for stage in args:
        with tempfile.TemporaryDirectory() as caches:
            if "--prepared" in sys.argv and stage == "drive":
                head = cold("prepare", caches)
                print(
                    f"  prepare_drive (worker): CPU {head['cpu']:6.1f} s, "
                    f"{head['compilations']} compilations"
                )
            r = cold(stage, caches, "--prepared" in sys.argv and stage == "pbs")
        print(
            f"  {stage}: wall {r['wall']:6.1f} s, CPU {r['cpu']:6.1f} s, "
            f"{r['compilations']} numba compilations; largest (inclusive wall):"
        )
        for name, seconds, _ in r["top"][:top]:  # type: ignore[index]
            print(f"    {seconds:6.1f} s  {name.removeprefix('roadtrain_jit_')}")


if __name__ == "__main__":
    main()

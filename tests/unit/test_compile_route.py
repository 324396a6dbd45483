"""One compile route, keyed by what each kernel calls: no stale kernel, no needless compilation.

* an edited formula (the IDM halved, in a temporary copy of the package) reaches the
  compiled traffic kernel that calls it from another module (it used to keep the old value);
* an edit to an unrelated module (a comment in ``cli/main.py``) compiles nothing: a simulation and
  a traffic rollout in a fresh process load every compiled form from the cache;
* a second combination of the same structure (another payload mass) compiles nothing on the C
  fast path and gives the numba path's result to round-off.

Compilations are counted (numba's ``.nbc`` cache files, generated C objects), not timed.
"""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import roadtrain
from roadtrain import jit
from roadtrain.models import OneTrackModel
from roadtrain.parameter_sets import load_combination
from roadtrain.sim import fast_rhs
from roadtrain.sim.manoeuvres import OpenLoopManoeuvre

_SCRIPT = """
import json
import numpy as np
from roadtrain.traffic.idm import idm_formula
from roadtrain.traffic.kernel import idm_rollout_kernel

p = np.array([[30.0, 1.5, 2.0, 1.0, 1.5, 4.0, 0.2, 0.1, 4.0, 0.0, 4.0]])
z = np.zeros(0)
zi = np.zeros(0, dtype=np.int64)
_, _, a = idm_rollout_kernel(0.1, 2, 0.0, np.zeros(1), np.array([10.0]),
                             np.zeros(1, dtype=np.int64), np.zeros(1, dtype=np.int64),
                             np.array([4.5]), p, np.ones(1, dtype=bool), z, z, z, zi, zi, 9.0)
out = {"public": float(idm_formula(10.0, 1e9, 0.0, 30.0, 1.5, 2.0, 1.0, 1.5, 4.0)),
       "kernel": float(a[0, 0])}
if SIMULATE:
    from roadtrain.models import OneTrackModel
    from roadtrain.parameter_sets import load_combination
    from roadtrain.sim.manoeuvres import OpenLoopManoeuvre
    model = OneTrackModel(load_combination("tractor_semitrailer_6x2"))
    result = OpenLoopManoeuvre().simulation(model).run()
    out["yaw"] = float(np.max(np.abs(result["yaw_rate_0"])))
print(json.dumps(out))
"""


def _copy_package(tmp_path: Path) -> Path:
    root = tmp_path / "pkg"
    shutil.copytree(
        Path(roadtrain.__file__).parent,
        root / "roadtrain",
        ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"),
    )
    return root


def _run(root: Path, cache: Path, simulate: bool) -> dict[str, float]:
    env = dict(os.environ, PYTHONPATH=str(root), ROADTRAIN_CACHE_DIR=str(cache))
    script = _SCRIPT.replace("SIMULATE", repr(simulate))
    done = subprocess.run(
        [sys.executable, "-c", script], env=env, capture_output=True, text=True, timeout=1800
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])  # type: ignore[no-any-return]


def _compiled_objects(*roots: Path) -> int:
    return sum(jit.compilation_count(r) for r in roots) + sum(
        1 for r in roots for _ in r.rglob("*.so")
    )


@pytest.mark.slow
def test_an_edited_formula_reaches_the_compiled_kernel_that_calls_it(tmp_path: Path) -> None:
    root = _copy_package(tmp_path)
    cache = tmp_path / "cache"
    before = _run(root, cache, simulate=False)
    # independent figure: IDM on a free road, a (1 - (v/v0)^4) = 1 - (1/3)^4
    assert before["public"] == pytest.approx(1.0 - (10.0 / 30.0) ** 4, rel=1e-14)
    assert before["kernel"] == pytest.approx(before["public"], rel=1e-14)
    idm = root / "roadtrain" / "traffic" / "idm.py"
    text = idm.read_text()
    old = "    return a * (1.0 - free - (s_star / gap) ** 2)\n"
    assert old in text
    new = "    return 0.5 * a * (1.0 - free - (s_star / gap) ** 2)\n"
    idm.write_text(text.replace(old, new))
    after = _run(root, cache, simulate=False)
    assert after["public"] == pytest.approx(0.5 * before["public"], rel=1e-14)
    assert after["kernel"] == pytest.approx(after["public"], rel=1e-14)


@pytest.mark.slow
def test_an_edit_to_an_unrelated_module_compiles_nothing(tmp_path: Path) -> None:
    root = _copy_package(tmp_path)
    cache = tmp_path / "cache"
    first = _run(root, cache, simulate=True)
    compiled = _compiled_objects(cache, root)
    generated = sorted(p.name for p in cache.rglob("*.py"))
    assert compiled > 0
    main = root / "roadtrain" / "cli" / "main.py"
    main.write_text(main.read_text() + "\n# an unrelated edit\n")
    again = _run(root, cache, simulate=True)
    assert again == first
    assert _compiled_objects(cache, root) == compiled
    assert sorted(p.name for p in cache.rglob("*.py")) == generated


def _heavier(name: str, factor: float) -> OneTrackModel:
    combination = load_combination(name)
    units = list(combination.units)
    last = units[-1]
    units[-1] = dataclasses.replace(
        last, mass=last.mass * factor, yaw_inertia=last.yaw_inertia * factor
    )
    return OneTrackModel(dataclasses.replace(combination, units=tuple(units)))


@pytest.mark.skipif(
    fast_rhs.find_compiler() is None or not fast_rhs.fast_path_enabled(),
    reason="no C compiler, or the fast path is switched off (ROADTRAIN_FAST_RHS=0)",
)
def test_a_second_combination_of_the_same_structure_compiles_nothing(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    base = _heavier("a_double_6x4", 1.0)
    first = OpenLoopManoeuvre().simulation(base).run()
    assert first.completed
    count = _compiled_objects(jit.cache_directory())

    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("compiled again")

    monkeypatch.setattr(fast_rhs, "generate_c", refuse)
    monkeypatch.setattr(fast_rhs.subprocess, "run", refuse)
    results = {}
    for factor in (0.7, 1.25):
        model = _heavier("a_double_6x4", factor)
        sim = OpenLoopManoeuvre().simulation(model)
        assert (
            sim.kernel.compiled_rhs(  # type: ignore[attr-defined]
                model.packed.arrays(), model.n_states, model.n_inputs
            )
            is not None
        )
        results[factor] = (sim, sim.run())
    assert _compiled_objects(jit.cache_directory()) == count
    monkeypatch.undo()
    # the numbers did reach the compiled equations: the heavier trailer answers differently ...
    light, heavy = results[0.7][1], results[1.25][1]
    assert not np.allclose(light["articulation_1"], heavy["articulation_1"], rtol=1e-3)
    # ... and each run equals the numba form of the generic equations to round-off
    monkeypatch.setenv("ROADTRAIN_FAST_RHS", "0")
    for sim, fast in results.values():
        slow = sim.run()
        scale = np.max(np.abs(slow.states), axis=0) + 1e-3
        assert np.max(np.abs(fast.states - slow.states) / scale) <= 1e-10

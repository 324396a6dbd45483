"""Compiled stage functions (``roadtrain.ocp.compiled``) against the ``SX`` interpreter.

Independent figure: the same CasADi ``SX`` function run in CasADi's virtual machine. The
generated C is compiled with IEEE arithmetic (no fast-math, no FMA contraction), so the compiled
values and Jacobians equal the interpreter's to round-off. The fallback (no compiler, or
``ROADTRAIN_OCP_COMPILE=0``) must hand back the ``SX`` functions and solve the same problem.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

ca = pytest.importorskip("casadi")

from roadtrain.models import OneTrackModel  # noqa: E402
from roadtrain.ocp import (  # noqa: E402
    CorneringOptions,
    CorneringProblem,
    ObjectiveWeights,
    compiled,
    thesis_curve,
)
from roadtrain.ocp.structured import StageFunctions  # noqa: E402
from roadtrain.parameter_sets import load_combination  # noqa: E402

needs_compiler = pytest.mark.skipif(
    compiled.find_compiler() is None, reason="no C compiler on the path"
)


@pytest.fixture
def cache(tmp_path, monkeypatch):  # type: ignore[no-untyped-def]
    # (roadtrain.jit.cache_directory is resolved once per process: patch its use here)
    monkeypatch.setattr(compiled, "cache_directory", lambda: tmp_path)
    monkeypatch.setenv("ROADTRAIN_OCP_COMPILE", "1")
    monkeypatch.setattr(compiled, "_LOADED", {})
    return tmp_path


def _toy() -> Any:
    x = ca.SX.sym("x", 3)
    p = ca.SX.sym("p", 2)
    f = ca.vertcat(ca.sin(x[0]) * ca.exp(p[0] * x[1]), ca.tanh(x[2] / p[1]), ca.sqrt(1 + x[0] ** 2))
    return ca.Function("toy_stage", [x, p], [f, ca.jacobian(f, x)])


@needs_compiler
def test_compiled_function_equals_the_interpreter_and_is_cached(cache) -> None:  # type: ignore[no-untyped-def]
    sx = _toy()
    (fast,) = compiled.compile_functions([sx])
    report = compiled.last_report()
    assert report is not None and report.compiled == 1 and report.fallback == 0
    assert fast is not sx and fast.name() == "toy_stage"
    assert len(list(cache.rglob("ocp_toy_stage_*.so"))) == 1
    rng = np.random.default_rng(3)
    for _ in range(5):
        x, p = rng.normal(size=3), 1.0 + rng.random(2)
        for a, b in zip(sx(x, p), fast(x, p), strict=True):
            np.testing.assert_allclose(np.asarray(b), np.asarray(a), rtol=1e-14, atol=1e-15)
    # a second request in a fresh process state loads the object from the disk cache
    compiled._LOADED.clear()
    (again,) = compiled.compile_functions([sx])
    report = compiled.last_report()
    assert report is not None and report.loaded == 1 and report.compiled == 0
    np.testing.assert_array_equal(np.asarray(again(x, p)[0]), np.asarray(fast(x, p)[0]))


def test_fallback_without_compiler_returns_the_sx_functions(cache, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    sx = _toy()
    monkeypatch.setattr(compiled, "find_compiler", lambda: None)
    assert not compiled.compilation_enabled()
    assert compiled.compile_functions([sx]) == [sx]
    monkeypatch.undo()
    monkeypatch.setattr(compiled, "cache_directory", lambda: cache)
    monkeypatch.setenv("ROADTRAIN_OCP_COMPILE", "0")
    assert not compiled.compilation_enabled()
    (same,) = compiled.compile_functions([sx])
    assert same is sx
    report = compiled.last_report()
    assert report is not None and report.fallback == 1
    assert not list(cache.rglob("ocp_*.so"))


@pytest.mark.slow
def test_forced_fallback_solves_through_the_sx_stages(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.setenv("ROADTRAIN_OCP_COMPILE", "0")
    model = OneTrackModel(load_combination("tractor_semitrailer_6x2"))
    options = CorneringOptions(start=80.0, length=40.0, intervals=4, substeps=1)
    road = thesis_curve()
    weights = ObjectiveWeights(jerk=1.0, offset=1.0)
    fallback = CorneringProblem(model, road, options, compiled=True)
    assert fallback.stages.compiled is False
    reference = CorneringProblem(model, road, options, compiled=False)
    a, b = fallback.solve(weights), reference.solve(weights)
    assert a.stats.success and a.stats.iterations == b.stats.iterations
    np.testing.assert_allclose(a.states, b.states, rtol=1e-12, atol=1e-12)


STAGE_FUNCTIONS = (
    "eval",
    "cost_eval",
    "constraint_eval",
    "gradient",
    "jacobian",
    "gauss_newton",
    "rti",
    "term_eval",
    "term_jacobian",
)


def _stage_point(pb: Any, options: CorneringOptions) -> tuple[Any, Any, Any, Any]:
    """A perturbed stage input ``a``, terminal input ``b`` and their parameters."""
    rng = np.random.default_rng(7)
    x = pb.initial_guess() + 0.05 * rng.standard_normal(pb.nx)
    lay = pb.nlp.layout
    a = x[lay.stage_vars[:, 1]]
    b = x[lay.term_vars]
    weights = np.array([0.3, 0.7, 1.1, 1e-2, 1e-3, 0.5, 0.2])
    q_fun = ca.Function("q", [pb.nlp.p], [pb.nlp.stage_q[:, 1], pb.nlp.term_q])
    vref = 15.0 + rng.random(options.intervals + 1)
    p = np.concatenate([weights, pb.road_parameters, vref])
    q, qt = (np.asarray(v).ravel() for v in q_fun(p))
    return a, b, q, qt


def _assert_same_stage(sx: Any, other: dict[str, Any], point: tuple[Any, Any, Any, Any]) -> None:
    a, b, q, qt = point
    for name in STAGE_FUNCTIONS:
        f_sx, f_c = getattr(sx, name), other[name]
        assert f_c is not f_sx
        args = (b, qt) if name.startswith("term") else (a, q)
        out_sx = f_sx(*args) if f_sx.n_out() > 1 else [f_sx(*args)]
        out_c = f_c(*args) if f_c.n_out() > 1 else [f_c(*args)]
        assert len(out_sx) == len(out_c)
        for u, v in zip(out_sx, out_c, strict=True):
            u, v = np.asarray(u), np.asarray(v)
            assert u.shape == v.shape
            np.testing.assert_allclose(v, u, rtol=1e-11, atol=1e-11 * max(1.0, np.abs(u).max()))


def test_composed_stage_equals_the_sx_stage_without_compiling() -> None:
    """The chain-rule composition (RK4 sensitivities over two steps, lane projection per
    point, cost gradient, Gauss-Newton block) of the uncompiled SX pieces against the SX
    stage's symbolic derivatives: the composition itself, no compiler involved."""
    from roadtrain.ocp.composed import StagePieces, compose_stage
    from roadtrain.ocp.cornering import N_WEIGHTS

    model = OneTrackModel(load_combination("tractor_semitrailer_6x2"))
    options = CorneringOptions(start=80.0, length=30.0, intervals=2, substeps=2)
    pb = CorneringProblem(model, thesis_curve(), options, compiled=False)
    sx = pb.stages
    sparsities = {
        "jac": sx.jac_sparsity,
        "gn": sx.gn_sparsity,
        "term_jac": sx.term_jac_sparsity,
    }
    pieces = StagePieces(pb.spatial).functions
    composed = compose_stage(pb.spatial, 2, pb.scale_z, pb.scale_w, N_WEIGHTS, sparsities, pieces)
    _assert_same_stage(sx, composed, _stage_point(pb, options))


@pytest.mark.slow
@needs_compiler
def test_compiled_stage_equals_the_sx_stage(cache) -> None:  # type: ignore[no-untyped-def]
    """The whole A-double stage from the compiled pieces (values and Jacobians, Gauss-Newton
    block, the combined real-time-iteration function, terminal stage)."""
    model = OneTrackModel(load_combination("a_double_6x4"))
    options = CorneringOptions(start=80.0, length=40.0, intervals=4, substeps=1)
    pb = CorneringProblem(model, thesis_curve(), options, compiled=False)
    sp = pb.spatial
    from roadtrain.ocp.composed import PIECES
    from roadtrain.ocp.cornering import N_WEIGHTS

    sx = StageFunctions(sp, 1, pb.scale_z, pb.scale_w, N_WEIGHTS)
    fast = StageFunctions(sp, 1, pb.scale_z, pb.scale_w, N_WEIGHTS, compiled=True)
    assert fast.compiled
    report = compiled.last_report()
    assert report is not None and report.compiled == len(PIECES) and report.fallback == 0
    assert len(list(cache.rglob("ocp_*.so"))) == len(PIECES)
    _assert_same_stage(
        sx, {n: getattr(fast, n) for n in STAGE_FUNCTIONS}, _stage_point(pb, options)
    )
    # a second stage of the same combination (another grid) loads the same pieces
    again = StageFunctions(sp, 2, pb.scale_z, pb.scale_w, N_WEIGHTS, compiled=True)
    report = compiled.last_report()
    assert again.compiled and report is not None and report.loaded == len(PIECES)
    a, _, q, _ = _stage_point(pb, options)
    # the Jacobian the compiled stage returns is the derivative of its own values (central
    # differences of the compiled eval, independent of any symbolic derivative)
    jac = np.asarray(fast.jacobian(a, q)[1]).ravel()
    rows, cols = fast.jac_sparsity.get_triplet()
    dense = np.zeros((fast.nz + fast.n_path, fast.na))
    dense[rows, cols] = jac
    h = 1e-6
    for k in (0, fast.nz + 1, fast.na - 1):
        e = np.zeros(fast.na)
        e[k] = h
        fd = (np.asarray(fast.eval(a + e, q)[1]) - np.asarray(fast.eval(a - e, q)[1])).ravel()
        np.testing.assert_allclose(dense[:, k], fd / (2 * h), rtol=1e-4, atol=1e-5)


def test_optimisation_level_follows_the_environment(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.delenv("ROADTRAIN_OCP_OPT", raising=False)
    assert compiled.default_flags() == compiled.CFLAGS
    monkeypatch.setenv("ROADTRAIN_OCP_OPT", "-O0")
    assert compiled.default_flags()[0] == "-O0"
    assert compiled.default_flags()[1:] == compiled.CFLAGS[1:]
    monkeypatch.setenv("ROADTRAIN_OCP_OPT", "-Ofast")  # not IEEE: refused, -O1 kept
    assert compiled.default_flags() == compiled.CFLAGS

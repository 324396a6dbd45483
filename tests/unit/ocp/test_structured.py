"""Stage-wise derivatives of the cornering NLP (``roadtrain.ocp.structured``).

Independent figures: CasADi's automatic derivatives of the same NLP built as one ``MX`` graph
(``structured=False``): the structured gradient, constraint Jacobian and upper triangle of the
Hessian of the Lagrangian must equal them at a random point with random multipliers (to
round-off); the Gauss-Newton residuals must rebuild the stage cost exactly (``|r|^2 + w_t dt``
is the cost by construction of the roots) and the Gauss-Newton block must be positive
semi-definite.
"""

from __future__ import annotations

import numpy as np
import pytest

ca = pytest.importorskip("casadi")

from roadtrain.models import OneTrackModel  # noqa: E402
from roadtrain.ocp import CorneringOptions, CorneringProblem, thesis_curve  # noqa: E402
from roadtrain.parameter_sets import load_combination  # noqa: E402

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def problems() -> tuple[CorneringProblem, CorneringProblem]:
    model = OneTrackModel(load_combination("a_double_6x4"))
    options = CorneringOptions(start=80.0, length=40.0, intervals=4)
    road = thesis_curve()
    return (
        CorneringProblem(model, road, options, compiled=False),
        CorneringProblem(model, road, options, structured=False),
    )


def _point(pb: CorneringProblem, seed: int, noise: float = 0.05) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    x = pb.initial_guess() + noise * rng.standard_normal(pb.nx)
    weights = np.array([0.3, 0.7, 1.1, 1e-2, 1e-3, 0.5, 0.2])
    n = pb.options.intervals
    vref = 15.0 + rng.random(n + 1)
    return x, np.concatenate([weights, pb.road_parameters, vref])


def test_structured_derivatives_equal_casadi_automatic(problems) -> None:  # type: ignore[no-untyped-def]
    structured, automatic = problems
    x, p = _point(structured, 1)
    nlp = structured.nlp
    solver = automatic.solver
    lam_g = np.random.default_rng(2).standard_normal(nlp.layout.ng)
    f_ref, grad_ref = (np.asarray(v) for v in solver.get_function("nlp_grad_f")(x, p))
    f, grad = (np.asarray(v) for v in nlp.grad_f(x, p))
    assert f == pytest.approx(f_ref, rel=1e-12)
    np.testing.assert_allclose(grad.ravel(), grad_ref.ravel(), rtol=1e-9, atol=1e-9)
    g_ref, jac_ref = solver.get_function("nlp_jac_g")(x, p)
    g, jac = nlp.jac_g(x, p)
    np.testing.assert_allclose(np.asarray(g).ravel(), np.asarray(g_ref).ravel(), atol=1e-10)
    np.testing.assert_allclose(
        np.asarray(ca.densify(jac)), np.asarray(ca.densify(jac_ref)), rtol=1e-9, atol=1e-8
    )
    h_ref = solver.get_function("nlp_hess_l")(x, p, 0.7, lam_g)
    h = nlp.hess_lag(x, p, 0.7, lam_g)
    h_ref = np.asarray(ca.densify(ca.triu(h_ref)))
    h = np.asarray(ca.densify(h))
    scale = np.max(np.abs(h_ref))
    np.testing.assert_allclose(h, h_ref, rtol=1e-8, atol=1e-9 * scale)


def test_gauss_newton_rebuilds_the_cost_and_is_psd(problems) -> None:  # type: ignore[no-untyped-def]
    structured, _ = problems
    st = structured.stages
    x, p = _point(structured, 3, noise=0.002)  # time steps stay positive
    stage_a = x[structured.nlp.layout.stage_vars[:, 1]]
    n = structured.options.intervals
    q_fun = ca.Function("q", [structured.nlp.p], [structured.nlp.stage_q])
    q = np.asarray(q_fun(p))[:, 1]
    cost, _ = st.eval(stage_a, q)
    assert float(st.residual_check(stage_a, q)) == pytest.approx(float(cost), rel=1e-12)
    block = np.asarray(ca.DM(st.gn_sparsity, st.gauss_newton(stage_a, q)).full())
    eig = np.linalg.eigvalsh(0.5 * (block + block.T))
    assert eig.min() >= -1e-9 * max(1.0, eig.max())
    assert n == 4


def test_rti_data_equal_the_separate_functions(problems) -> None:  # type: ignore[no-untyped-def]
    structured, _ = problems
    nlp = structured.nlp
    x, p = _point(structured, 4, noise=0.002)
    data = ca.Function("data", [nlp.x, nlp.p], list(nlp.rti_data))(x, p)
    hess = ca.Function("gn", [nlp.x, nlp.p], [nlp.gn_hessian])(x, p)
    _, grad = nlp.grad_f(x, p)
    g, jac = nlp.jac_g(x, p)
    for got, want in zip(data, (hess, grad, g, jac), strict=True):
        np.testing.assert_allclose(
            np.asarray(ca.densify(got)), np.asarray(ca.densify(want)), rtol=1e-12, atol=1e-12
        )

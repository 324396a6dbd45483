"""The linearised model: against finite differences, a hand-derived textbook model, and the
nonlinear model at small amplitude (issue 2, acceptance 6)."""

from __future__ import annotations

import numpy as np
import pytest
from finite_differences import fd_jacobians
from scipy import signal

from roadtrain.models import OneTrackModel, Resistance, linearise
from roadtrain.parameter_sets import load_combination
from roadtrain.sim import Simulation, SingleSine
from roadtrain.vehicle import static_loads

NO_RESISTANCE = Resistance(rolling_coefficient=0.0, drag_area=0.0)


@pytest.mark.parametrize("name", ["tractor_semitrailer_6x2", "a_double_6x4"])
def test_linearisation_equals_a_finite_difference_jacobian(name: str) -> None:
    model = OneTrackModel(load_combination(name), resistance=NO_RESISTANCE)
    speed = 22.0
    lin = linearise(model, speed)
    x0 = model.initial_state(speed)
    u0 = np.zeros(model.n_inputs)
    keep = [model.state_names.index(s) for s in lin.state_names]
    steer = [model.input_names.index(s) for s in lin.input_names]
    a_fd, b_fd = fd_jacobians(model, x0, u0, steer)
    scale = np.max(np.abs(lin.a))
    np.testing.assert_allclose(lin.a, a_fd[np.ix_(keep, keep)], atol=1e-6 * scale)
    np.testing.assert_allclose(lin.b, b_fd[keep], atol=1e-6 * np.max(np.abs(lin.b)))


def _textbook_tractor_semitrailer(combination, speed: float) -> np.ndarray:  # type: ignore[no-untyped-def]
    """The classic linear yaw-plane tractor-semitrailer model, written from the free-body
    diagrams with an explicit hitch force (small angles, constant speed U, linear tyres
    F = -C alpha), as in the linear articulated-vehicle literature (e.g. Vlk, Vehicle System
    Dynamics 11, 1982; Ellis, Vehicle Dynamics, 1969):

        m1 (dv1/dt + U r1) = sum F1 - Fh          I1 dr1/dt = sum l1 F1 - c Fh
        m2 (dv2/dt + U r2) = sum F2 + Fh          I2 dr2/dt = sum l2 F2 + d Fh
        v2 = v1 + c r1 - d r2 + U theta,  r2 = r1 - dtheta/dt

    with c the hitch position on the tractor and d the kingpin position on the trailer (both
    from the unit CoGs, + ahead). Returns A for z = [v1, r1, theta, dtheta/dt].
    """
    tractor, trailer = combination.units
    coupling = combination.couplings[0]
    loads = static_loads(combination).axle_loads
    cc = [[a.tyre.cornering_coefficient for a in u.axles] for u in combination.units]
    l1 = np.array([a.position - tractor.cog_x for a in tractor.axles])
    l2 = np.array([a.position - trailer.cog_x for a in trailer.axles])
    c1 = np.array(cc[0]) * np.array(loads[0])
    c2 = np.array(cc[1]) * np.array(loads[1])
    c = coupling.towing_x - tractor.cog_x
    d = coupling.towed_x - trailer.cog_x
    m1, m2, i1, i2 = tractor.mass, trailer.mass, tractor.yaw_inertia, trailer.yaw_inertia
    u = speed

    def derivative(z: np.ndarray) -> np.ndarray:
        v1, r1, theta, dtheta = z
        r2 = r1 - dtheta
        v2 = v1 + c * r1 - d * r2 + u * theta
        f1 = -c1 * (v1 + l1 * r1) / u
        f2 = -c2 * (v2 + l2 * r2) / u
        # unknowns w = [dv1, dr1, ddtheta, Fh];  dv2 = dv1 + c dr1 - d (dr1 - ddtheta) + U dtheta
        mat = np.array(
            [
                [m1, 0.0, 0.0, 1.0],
                [0.0, i1, 0.0, c],
                [m2, m2 * (c - d), m2 * d, -1.0],
                [0.0, i2, -i2, -d],
            ]
        )
        rhs = np.array(
            [
                f1.sum() - m1 * u * r1,
                (l1 * f1).sum(),
                f2.sum() - m2 * u * r2 - m2 * u * dtheta,
                (l2 * f2).sum(),
            ]
        )
        dv1, dr1, ddtheta, _ = np.linalg.solve(mat, rhs)
        return np.array([dv1, dr1, dtheta, ddtheta])

    return np.column_stack([derivative(e) for e in np.eye(4)])


@pytest.mark.parametrize("speed", [15.0, 25.0])
def test_tractor_semitrailer_matches_the_hand_derived_linear_equations(speed: float) -> None:
    combination = load_combination("tractor_semitrailer_6x2")
    lin = linearise(OneTrackModel(combination, resistance=NO_RESISTANCE), speed)
    order = [
        lin.state_names.index(s)
        for s in ("vy_0", "yaw_rate_0", "articulation_0", "articulation_rate_0")
    ]
    a_book = _textbook_tractor_semitrailer(combination, speed)
    np.testing.assert_allclose(
        lin.a[np.ix_(order, order)], a_book, rtol=1e-9, atol=1e-9 * np.max(np.abs(a_book))
    )
    book_modes = np.sort_complex(np.linalg.eigvals(a_book))
    ours = np.sort_complex(
        np.array(
            [m.eigenvalue for m in lin.modes()]
            + [m.eigenvalue.conjugate() for m in lin.modes() if m.eigenvalue.imag > 0]
        )
    )
    np.testing.assert_allclose(ours, book_modes, rtol=1e-8)


def test_small_amplitude_nonlinear_response_matches_the_linear_one() -> None:
    model = OneTrackModel(load_combination("a_double_6x4"), resistance=NO_RESISTANCE)
    speed = 22.0
    lin = linearise(model, speed)
    steer = SingleSine(amplitude=1e-3, frequency=0.4, start=0.5)
    sim = Simulation(model, {"steer": steer}, duration=8.0, initial_speed=speed)
    result = sim.run()
    system = signal.StateSpace(lin.a, lin.b, lin.c, lin.d)
    _, y, _ = signal.lsim(system, steer.value(result.time), result.time, interp=True)
    for k, name in enumerate(lin.output_names):
        reference = y[:, k]
        assert np.max(np.abs(result[name] - reference)) < 2e-3 * np.max(np.abs(reference)), name

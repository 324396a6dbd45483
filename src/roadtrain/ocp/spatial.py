"""The one-track model in spatial coordinates: station s as the independent variable.

State ``z = [n, xi, theta_1.., v_x, v_y, r, dtheta_1.., t, delta, a]``: lateral offset ``n`` [m]
of unit 0's CoG from the reference line (left positive), heading error ``xi = psi - psi_r(s)``
[rad], the articulation angles, the body velocities of unit 0 and the articulation rates (the
model's own), the time ``t`` [s], the steer angle ``delta`` [rad] and the acceleration request
``a`` [m/s^2]. Controls ``w = [d delta/dt, da/dt]`` [rad/s, m/s^3]: steer rate and
longitudinal jerk request.

With ``s_dot = (v_x cos xi - v_y sin xi) / (1 - n kappa)`` (the speed of the CoG's foot point
along the line), ``dn/dt = v_x sin xi + v_y cos xi`` and ``dxi/dt = r - kappa s_dot``, every
state obeys ``dz/ds = (dz/dt) / s_dot``; the time is a state (``dt/ds = 1 / s_dot``), so the final
time is free without any transformation of the horizon.

The front-axle acceleration (opt 2 and opt 3 act on the tractor's front axle, thesis 5.2) in
tractor axes is ``a_f = (a_x - r^2 l_f, a_y + dr/dt l_f)`` from the CoG accelerations, yaw rate
and yaw acceleration; its jerk is the exact time derivative of those components along the
motion, ``j_f = (d a_f / d x) dx/dt + (d a_f / d delta) d delta/dt + (d a_f / d a) da/dt`` (chain
rule through the equations, CasADi ``jtimes``), the road grade held over the instant.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from roadtrain.ocp.adapter import VehicleAdapter
from roadtrain.ocp.road_frame import RoadFrame, interval_road, node_lane, project

__all__ = ["SpatialModel"]


class SpatialModel:
    """Spatial dynamics, path constraints and outputs of a combination on a road (CasADi).

    Parameters
    ----------
    adapter
        The vehicle seen through the reduced inputs.
    frame
        The road functions.
    """

    def __init__(self, adapter: VehicleAdapter, frame: RoadFrame) -> None:
        import casadi as ca

        self.adapter = adapter
        self.frame = frame
        nu = adapter.n_units
        self.n_units = nu
        self.nz = 2 * nu + 6
        self.nw = 2
        # index helpers into z
        self.i_n, self.i_xi = 0, 1
        self.i_vx = 2 + (nu - 1)
        self.i_t = self.nz - 3
        self.i_steer = self.nz - 2
        self.i_acc = self.nz - 1
        self.state_names = (
            ["offset", "heading_error"]
            + [f"articulation_{i}" for i in range(nu - 1)]
            + ["vx_0", "vy_0", "yaw_rate_0"]
            + [f"articulation_rate_{i}" for i in range(nu - 1)]
            + ["time", "steer", "acceleration_request"]
        )
        self.control_names = ("steer_rate", "jerk_request")
        system = adapter.system
        self.kinematic_wheelbase = float(system.axle_x[0] - system.kinematic_axle_x[0])

        z = ca.SX.sym("z", self.nz)
        w = ca.SX.sym("w", self.nw)
        u = ca.SX.sym("u")  # position in the interval, sigma / ds
        cd = ca.SX.sym("cd", frame.n_interval_coefficients)
        cp = ca.SX.sym("cp", frame.n_node_coefficients)
        kappa, grade = interval_road(cd, u)
        n, xi = z[0], z[1]
        steer, acc = z[self.i_steer], z[self.i_acc]
        rates = z[2 + (nu - 1) : 2 + (nu - 1) + 3 + (nu - 1)]
        # the instant as functions of purely symbolic arguments (for the chain-rule jerk)
        xs = ca.SX.sym("x", adapter.n_states)
        st, ac, gr = ca.SX.sym("steer"), ca.SX.sym("acc"), ca.SX.sym("grade")
        ws = ca.SX.sym("w", 2)
        inst = adapter.symbols(xs, st, ac, gr)
        acc_s = inst.front_axle_acc
        jerk_s = ca.jtimes(acc_s, xs, inst.dx) + ca.jtimes(acc_s, ca.vertcat(st, ac), ws)
        instant_dyn = ca.Function("instant_dyn", [xs, st, ac, gr, ws], [inst.dx, acc_s, jerk_s])
        instant_out = ca.Function(
            "instant_out",
            [xs, st, ac, gr],
            [
                inst.points,
                inst.axle_fx,
                inst.axle_fy,
                inst.axle_fz,
                inst.unit_ay,
                inst.axle_forces_in,
            ],
        )
        # the equations are invariant to translation and rotation: evaluate them at the origin
        x_local = ca.vertcat(0.0, 0.0, 0.0, z[2 : 2 + (nu - 1)], rates)
        dx, acc_f, jerk_f = instant_dyn(x_local, steer, acc, grade, w)
        vx, vy = z[self.i_vx], z[self.i_vx + 1]
        s_dot = (vx * ca.cos(xi) - vy * ca.sin(xi)) / (1.0 - n * kappa)
        n_dot = vx * ca.sin(xi) + vy * ca.cos(xi)
        xi_dot = rates[2] - kappa * s_dot
        z_dot = ca.vertcat(n_dot, xi_dot, dx[3:], 1.0, w[0], w[1])
        self.dynamics = ca.Function(
            "spatial_dynamics", [z, w, u, cd], [z_dot / s_dot], ["z", "w", "u", "cd"], ["dz_ds"]
        )
        # path constraints at a node: the node's tangent frame has unit 0's CoG at (0, n)
        grade0 = interval_road(cd, 0.0)[1]
        kappa0 = interval_road(cd, 0.0)[0]
        x_node = ca.vertcat(0.0, n, xi, z[2 : 2 + (nu - 1)], rates)
        _, acc0, jerk0 = instant_dyn(x_local, steer, acc, grade0, w)
        pts, fx, fy, fz, unit_ay, forces_in = instant_out(x_node, steer, acc, grade0)
        sigmas, offsets, margins_r, margins_l = [], [], [], []
        for k in range(pts.shape[0]):
            sk, dk = project(cp, pts[k, 0], pts[k, 1])
            right, left = node_lane(cp, sk)
            sigmas.append(sk)
            offsets.append(dk)
            margins_r.append(dk - right)
            margins_l.append(left - dk)
        mu_x = ca.DM(inst.axle_mu_x)
        mu_y = ca.DM(inst.axle_mu_y)
        friction = (fx / (mu_x * fz)) ** 2 + (fy / (mu_y * fz)) ** 2
        ay_last = unit_ay[nu - 1]
        self.n_points = int(pts.shape[0])
        self.n_axles = adapter.n_axles
        path = ca.vertcat(*margins_r, *margins_l, friction, ay_last)
        self.path = ca.Function("path", [z, w, cd, cp], [path])
        #: the node's inputs to :attr:`path` before the lane projection: the points' x then y
        #: in the node's tangent frame [m], the friction usage per axle [-] and the last unit's
        #: lateral acceleration [m/s^2] (:mod:`roadtrain.ocp.composed` projects the points)
        self.node_values = ca.Function(
            "node_values", [z, w, cd, cp], [ca.vertcat(pts[:, 0], pts[:, 1], friction, ay_last)]
        )
        self.n_path = int(path.shape[0])
        s_dot0 = (vx * ca.cos(xi) - vy * ca.sin(xi)) / (1.0 - n * kappa0)
        outputs = ca.vertcat(
            acc0,
            jerk0,
            s_dot0,
            ay_last,
            friction,
            ca.vertcat(*offsets),
            ca.vertcat(*sigmas),
            unit_ay,
            forces_in,
            ca.vertcat(*margins_r, *margins_l),
        )
        self.outputs = ca.Function("outputs", [z, w, cd, cp], [outputs])
        # cost integrands per unit time at a node: |a_f|^2, |j_f|^2, steer rate^2, jerk
        # request^2, offset from the lane centre^2, speed error^2 (against a reference speed)
        vref = ca.SX.sym("vref")
        centre = 0.5 * (node_lane(cp, 0.0)[0] + node_lane(cp, 0.0)[1])
        self.n_integrands = 6
        roots = [acc0, jerk0, w[0], w[1], n - centre, vx - vref]
        self.integrand_roots = ca.Function(
            "integrand_roots", [z, w, cd, cp, vref], [ca.vertcat(*roots)]
        )
        self.integrands = ca.Function(
            "integrands",
            [z, w, cd, cp, vref],
            [ca.vertcat(*[ca.sumsqr(r) for r in roots])],
        )

        sizes = [
            ("front_axle_acc", 2),
            ("front_axle_jerk", 2),
            ("s_dot", 1),
            ("last_unit_ay", 1),
            ("friction_usage", self.n_axles),
            ("point_offset", self.n_points),
            ("point_sigma", self.n_points),
            ("unit_ay", nu),
            ("axle_force_input", self.n_axles),
            ("lane_clearance", 2 * self.n_points),
        ]
        self.output_layout: dict[str, tuple[int, int]] = {}
        start = 0
        for name, size in sizes:
            self.output_layout[name] = (start, start + size)
            start += size

    # --- discretisation ---------------------------------------------------------------------
    def shooting(self, substeps: int) -> Any:
        """RK4 over one interval of length ``ds`` in ``substeps`` steps: ``(z, w, cd, ds)``
        to the end state."""
        import casadi as ca

        z = ca.SX.sym("z", self.nz)
        w = ca.SX.sym("w", self.nw)
        cd = ca.SX.sym("cd", self.frame.n_interval_coefficients)
        ds = ca.SX.sym("ds")
        h = ds / substeps
        du = 1.0 / substeps
        zk = z
        uk = 0.0
        for _ in range(substeps):
            k1 = self.dynamics(zk, w, uk, cd)
            k2 = self.dynamics(zk + 0.5 * h * k1, w, uk + 0.5 * du, cd)
            k3 = self.dynamics(zk + 0.5 * h * k2, w, uk + 0.5 * du, cd)
            k4 = self.dynamics(zk + h * k3, w, uk + du, cd)
            zk = zk + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
            uk = uk + du
        return ca.Function("shoot", [z, w, cd, ds], [zk], ["z", "w", "cd", "ds"], ["zf"])

    def straight_guess(self, stations: np.ndarray, speed: float) -> np.ndarray:
        """States at ``stations`` for running along the lane centre at ``speed`` [m/s], steered
        kinematically (``delta = kappa * wheelbase``): an initial guess, ``(nz, len)``."""
        z = np.zeros((self.nz, len(stations)))
        z[self.i_n] = self.frame.lane_centre(stations)
        z[self.i_vx] = speed
        z[self.i_t] = (stations - stations[0]) / speed
        z[self.i_steer] = self.frame.curvature(stations) * self.kinematic_wheelbase
        return z

"""The receding-horizon loop: predict, choose, actuate, step the plant and the traffic.

Every control cycle (default 10 Hz) the predictor runs from the *measured* state (the plant's
state, optionally with Gaussian measurement noise), the chosen candidate's first cycle goes to the
plant as road-wheel angle and acceleration requests through :func:`~roadtrain.tsp.actuation.
allocate` (optionally delayed by a whole number of prediction steps), the plant (one-track or
two-track model) advances one cycle, and the traffic advances with the plant's unit boxes as
the subject vehicle. The driver's memory goes on along the chosen candidate. Every cycle is logged:
each candidate, its least margins, its cost, the choice; and the plant's actual least gap to the
traffic and to the road edges (the ground truth the decisions are judged by).
"""

from __future__ import annotations

import time as _time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from roadtrain.driver import kernel as K
from roadtrain.errors import RoadtrainValidationError
from roadtrain.geometry import min_gaps
from roadtrain.models.one_track_equations import unit_poses
from roadtrain.quantities import check_nonnegative
from roadtrain.sim.stepper import Stepper
from roadtrain.traffic import EmulatedTraffic
from roadtrain.traffic.prediction import ConstantAccelerationPredictor, Predictor
from roadtrain.traffic.subject import SubjectBox, SubjectVehicle
from roadtrain.tsp.actuation import Actuation, acceleration_request, allocate
from roadtrain.tsp.candidates import Manoeuvre, lane_change_progress
from roadtrain.tsp.kernels import road_margins
from roadtrain.tsp.predictor import CycleResult, TrafficSituationPredictor
from roadtrain.tsp.traffic_forecast import forecast_users

__all__ = ["LoopOptions", "DriveResult", "DriveLoop"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, slots=True, kw_only=True)
class LoopOptions:
    """Options of the loop.

    Parameters
    ----------
    position_noise
        Standard deviation of the measured position [m] (0: exact).
    heading_noise
        Standard deviation of the measured headings and articulation angles [rad].
    speed_noise
        Standard deviation of the measured speed [m/s].
    actuator_delay
        Delay of the requests [s], a whole number of prediction steps.
    traffic_prediction
        How the road users are predicted (a :class:`~roadtrain.traffic.prediction.Predictor`;
        default constant acceleration).
    seed
        Seed of the measurement noise.
    """

    position_noise: float = field(default=0.0, metadata={"unit": "m"})
    heading_noise: float = field(default=0.0, metadata={"unit": "rad"})
    speed_noise: float = field(default=0.0, metadata={"unit": "m/s"})
    actuator_delay: float = field(default=0.0, metadata={"unit": "s"})
    traffic_prediction: Predictor = field(default_factory=ConstantAccelerationPredictor)
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("position_noise", "heading_noise", "speed_noise", "actuator_delay"):
            check_nonnegative(name, getattr(self, name))


@dataclass(frozen=True, slots=True)
class DriveResult:
    """The loop's record: per cycle the time, plant state, choice and ground-truth margins, and
    the cycle log (one row per candidate per cycle)."""

    times: FloatArray
    states: FloatArray
    chosen: tuple[str, ...]
    lane: NDArray[np.int64]
    actual_gap: FloatArray
    actual_unit_gaps: FloatArray
    actual_road_margin: FloatArray
    fallback: NDArray[np.bool_]
    violating: NDArray[np.bool_]
    cycle_seconds: FloatArray
    log: list[dict[str, Any]]
    stage_seconds: dict[str, FloatArray]
    unit_boxes: FloatArray = field(default_factory=lambda: np.zeros((0, 0, 5)))
    traffic_boxes: tuple[FloatArray, ...] = ()
    #: Per cycle, ``(vehicle id, unit)`` of each row of :attr:`traffic_boxes` (``(m, 2)`` ints):
    #: the identity of a road user's box across cycles.
    traffic_keys: tuple[NDArray[np.int64], ...] = ()
    predicted_paths: tuple[FloatArray, ...] = ()

    @property
    def collided(self) -> bool:
        """Whether any unit's body touched any road user at any cycle."""
        return bool(np.any(self.actual_gap <= 0.0))

    @property
    def left_road(self) -> bool:
        """Whether any body corner or axle end left the road at any cycle."""
        return bool(np.any(self.actual_road_margin < 0.0))

    def manoeuvres(self) -> list[str]:
        """The chosen manoeuvres in order, repeats removed."""
        out: list[str] = []
        for m in self.chosen:
            if not out or out[-1] != m:
                out.append(m)
        return out

    def to_dataframe(self) -> Any:
        """The cycle log as a pandas DataFrame (pandas imported lazily)."""
        import pandas as pd

        return pd.DataFrame(self.log)

    def write_parquet(self, path: Any) -> None:
        """Write the cycle log to Parquet."""
        self.to_dataframe().to_parquet(path, index=False)

    def summary(self) -> dict[str, Any]:
        """Manoeuvres chosen, least margins, constraint hits, cycle times."""
        return {
            "manoeuvres": self.manoeuvres(),
            "cycles": int(self.times.size),
            "min_gap_m": float(np.min(self.actual_gap)) if self.actual_gap.size else np.inf,
            "min_road_margin_m": float(np.min(self.actual_road_margin)),
            "collided": self.collided,
            "left_road": self.left_road,
            "fallback_cycles": int(np.sum(self.fallback)),
            "violating_cycles": int(np.sum(self.violating)),
            "cycle_ms_median": float(np.median(self.cycle_seconds) * 1e3),
            "cycle_ms_p99": float(np.percentile(self.cycle_seconds, 99) * 1e3),
        }


class DriveLoop:
    """The TSP closed around a plant in traffic.

    Parameters
    ----------
    predictor
        The traffic situation predictor (its model, road and configuration).
    traffic
        The traffic (the built-in emulation; its ``dt`` must equal the control cycle).
    plant
        The plant model (default the predictor's one-track model; the two-track model works).
    lane_id, speed, station
        Start lane, speed [m/s] and station [m] of the tractor's CoG.
    options
        Noise, delay, traffic prediction.
    requested
        A manoeuvre requested by a route layer (bonus in the arbiter), or none.
    """

    def __init__(
        self,
        predictor: TrafficSituationPredictor,
        traffic: EmulatedTraffic,
        *,
        plant: Any = None,
        lane_id: int,
        speed: float,
        station: float = 50.0,
        options: LoopOptions | None = None,
        requested: Manoeuvre | None = None,
    ) -> None:
        cfg = predictor.config
        if abs(traffic.dt - cfg.cycle) > 1e-9:
            raise RoadtrainValidationError(
                "traffic.dt", traffic.dt, f"must equal the cycle {cfg.cycle}"
            )
        self.predictor = predictor
        self.traffic = traffic
        self.options = options or LoopOptions()
        self.requested = requested
        model = predictor.model
        self.plant_model = plant or model
        delay_steps = self.options.actuator_delay / cfg.dt
        if abs(delay_steps - round(delay_steps)) > 1e-9:
            raise RoadtrainValidationError(
                "actuator_delay",
                self.options.actuator_delay,
                f"must be a multiple of dt = {cfg.dt}",
            )
        self._delay = int(round(delay_steps))
        self._rng = np.random.default_rng(self.options.seed)
        from roadtrain.driver import TwoPointDriver

        lane_driver = TwoPointDriver(
            model, predictor.samples, predictor.parameters, lane_id=lane_id
        )
        x1 = lane_driver.vehicle_state(speed, station=station)
        self._x0 = self._to_plant(x1)
        self.actuation = Actuation(self.plant_model.n_inputs, len(self.predictor.axle_geo))
        self.plant = Stepper(self.plant_model, self.actuation, initial_state=self._x0, dt=cfg.dt)
        self.driver_state = predictor.initial_driver_state(lane_id, x1)
        self._row = lane_driver._params
        self._pending = np.zeros((self._delay, self.plant_model.n_inputs))
        self._pending[:, :] = allocate(self._row, 0.0, 0.0, 0.0, speed, self.plant_model.n_inputs)
        self._names1 = list(model.state_names)

    # --- state mapping ------------------------------------------------------------------------
    def _to_plant(self, x1: FloatArray) -> FloatArray:
        if self.plant_model is self.predictor.model:
            return np.array(x1, dtype=float)
        x = self.plant_model.initial_state(float(x1[self.predictor.model.nq]))
        names = list(self.plant_model.state_names)
        for i, name in enumerate(self.predictor.model.state_names):
            x[names.index(name)] = x1[i]
        return np.asarray(x, dtype=float)

    def measured(self) -> FloatArray:
        """The one-track state seen by the predictor (with the measurement noise)."""
        xp = self.plant.state
        names = list(self.plant_model.state_names)
        x = np.array([xp[names.index(n)] for n in self.predictor.model.state_names])
        o = self.options
        nq = self.predictor.model.nq
        if o.position_noise > 0.0:
            x[:2] += self._rng.normal(0.0, o.position_noise, 2)
        if o.heading_noise > 0.0:
            x[2:nq] += self._rng.normal(0.0, o.heading_noise, nq - 2)
        if o.speed_noise > 0.0:
            x[nq] += self._rng.normal(0.0, o.speed_noise)
        return x

    def _unit_boxes(self, x1: FloatArray) -> FloatArray:
        """Body boxes ``(U, 5)`` of the plant now."""
        poses = np.asarray(unit_poses(x1, self.predictor.model.packed.unit_real))
        geo = self.predictor.box_geo
        out = np.empty((poses.shape[0], 5))
        out[:, 0] = poses[:, 0] + geo[:, 0] * np.cos(poses[:, 2])
        out[:, 1] = poses[:, 1] + geo[:, 0] * np.sin(poses[:, 2])
        out[:, 2] = poses[:, 2]
        out[:, 3] = geo[:, 1]
        out[:, 4] = geo[:, 2]
        return out

    def _subject(self, boxes: FloatArray, speed: float, acc: float) -> SubjectVehicle:
        return SubjectVehicle(
            boxes=tuple(
                SubjectBox(x=b[0], y=b[1], heading=b[2], length=b[3], width=b[4]) for b in boxes
            ),
            speed=max(speed, 0.0),
            acceleration=acc,
        )

    # --- run --------------------------------------------------------------------------------------
    def run(
        self, duration: float, *, progress: Callable[[float, CycleResult], None] | None = None
    ) -> DriveResult:
        """Drive for ``duration`` [s]; ``progress(time, cycle)`` is called after every cycle."""
        pred = self.predictor
        cfg = pred.config
        n_cycles = int(round(duration / cfg.cycle))
        k1 = cfg.cycle_steps
        nq1 = pred.model.nq
        n_in = self.plant_model.n_inputs
        times, states, chosen, lanes = [], [], [], []
        gaps, unit_gaps, road_m, fallback, violating, secs = [], [], [], [], [], []
        stages: dict[str, list[float]] = {
            "traffic": [],
            "candidates": [],
            "constraints": [],
            "choice": [],
        }
        log: list[dict[str, Any]] = []
        all_boxes: list[FloatArray] = []
        all_traffic: list[FloatArray] = []
        all_keys: list[NDArray[np.int64]] = []
        paths: list[FloatArray] = []
        previous: Manoeuvre | None = None
        x1 = self.measured()
        self.traffic.step(self._subject(self._unit_boxes(x1), float(x1[nq1]), 0.0))
        for _cycle in range(n_cycles):
            now = self.plant.time
            tic = _time.perf_counter()
            x1 = self.measured()
            snap = self.traffic.snapshot()
            s_front = (
                float(self.driver_state[K.S_S])
                - float(self._row[K.P_EYE])
                + float(self._row[K.P_FRONT])
            )
            users = forecast_users(
                snap, self.traffic.table, pred.samples, horizon=cfg.horizon, dt=cfg.dt,
                predictor=self.options.traffic_prediction, subject_front=s_front,
                time_gap=cfg.time_gap,
            )  # fmt: skip
            t_traffic = _time.perf_counter() - tic
            result = pred.predict(
                x1, self.driver_state, users, now=now, previous=previous, requested=self.requested
            )
            secs.append(_time.perf_counter() - tic)
            stages["traffic"].append(t_traffic)
            for key, value in result.timings.items():
                stages[key].append(value)
            c = result.choice.index
            previous = result.chosen.manoeuvre
            # actuation: the chosen candidate's first cycle as requests, through the allocation
            us = result.inputs[c, :k1]
            v_pred = result.states[c, :k1, nq1]
            acc = acceleration_request(self._row, us, v_pred)
            steer = us[:, int(self._row[K.P_STEER])]
            grade = us[:, int(self._row[K.P_GRADE_IN])]
            request = allocate(self._row, steer, acc, grade, v_pred, n_in)
            queue = np.vstack([self._pending, request]) if self._delay else request
            play, self._pending = queue[:k1], queue[k1:]
            t_grid = now + cfg.dt * np.arange(k1 + 1, dtype=np.float64)
            self.actuation.set(self.actuation.table(t_grid, np.vstack([play, play[-1:]])))
            self.plant.set_params(self.actuation.params())
            self.plant.advance(k1)
            self.driver_state = result.next_states[c].copy()
            self._request_done()
            # ground truth after the cycle
            xp = self.plant.state
            names = list(self.plant_model.state_names)
            x_true = np.array([xp[names.index(n)] for n in pred.model.state_names])
            boxes = self._unit_boxes(x_true)
            self.traffic.step(self._subject(boxes, float(x_true[nq1]), float(acc[-1])))
            objs = self.traffic.objects()
            users_now = np.stack([objs.x, objs.y, objs.heading, objs.length, objs.width], axis=1)
            ug = (
                min_gaps(boxes[None], users_now[None])[0]
                if len(objs)
                else np.full(len(boxes), np.inf)
            )
            rm = self._road_margin(x_true)
            times.append(self.plant.time)
            states.append(xp)
            chosen.append(previous.value)
            lanes.append(int(self.driver_state[K.S_TARGET]))
            gaps.append(float(np.min(ug)))
            unit_gaps.append(ug)
            road_m.append(rm)
            fallback.append(result.choice.fallback)
            violating.append(result.choice.violating)
            all_boxes.append(boxes)
            all_traffic.append(users_now)
            all_keys.append(np.stack([objs.vehicle_id, objs.unit], axis=1).astype(np.int64))
            paths.append(result.boxes[:, :, 0, :2].copy())
            for rec in result.summary():
                log.append({"time": now, **rec})
            if progress is not None:
                progress(self.plant.time, result)
        return DriveResult(
            times=np.array(times),
            states=np.array(states),
            chosen=tuple(chosen),
            lane=np.array(lanes, dtype=np.int64),
            actual_gap=np.array(gaps),
            actual_unit_gaps=np.array(unit_gaps),
            actual_road_margin=np.array(road_m),
            fallback=np.array(fallback, dtype=bool),
            violating=np.array(violating, dtype=bool),
            cycle_seconds=np.array(secs),
            log=log,
            stage_seconds={k: np.array(v) for k, v in stages.items()},
            unit_boxes=np.array(all_boxes),
            traffic_boxes=tuple(all_traffic),
            traffic_keys=tuple(all_keys),
            predicted_paths=tuple(paths),
        )

    def _request_done(self) -> None:
        """Clear the route layer's lane-change request once that lane change is completed."""
        req = self.requested
        if req is None or not req.is_lane_change:
            return
        st = self.driver_state
        mode = {Manoeuvre.LANE_CHANGE_LEFT: 1, Manoeuvre.LANE_CHANGE_RIGHT: 2}[req]
        if int(st[K.S_MODE]) == mode and lane_change_progress(self._row, st) >= 1.0:
            self.requested = None

    def _road_margin(self, x1: FloatArray) -> float:
        pred = self.predictor
        poses = np.asarray(unit_poses(x1, pred.model.packed.unit_real))
        boxes = np.empty((1, 1, poses.shape[0], 5))
        road = np.empty((1, 1))
        corridor = np.empty((1, 1))
        road_margins(
            self._row, poses[None, None], pred.box_geo, pred.axle_geo,
            np.zeros(1, dtype=np.int64), boxes, road, corridor,
        )  # fmt: skip
        return float(road[0, 0])

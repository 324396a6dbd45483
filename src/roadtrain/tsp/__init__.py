"""Traffic situation prediction: candidates, predictor, constraints, arbiter, loop (thesis 5).

Layer 5 (DESIGN.md section 2): imports driver, traffic, sim, models, geometry and below; never
pbs, viz or cli.
"""

from roadtrain.sim.kernel import Integrator
from roadtrain.tsp.arbiter import Choice, choose
from roadtrain.tsp.candidates import Candidate, Manoeuvre
from roadtrain.tsp.config import CostWeights, TrafficModel, TSPConfig, lateral_limit
from roadtrain.tsp.constraints import CONSTRAINTS, Margins
from roadtrain.tsp.predictor import (
    CycleResult,
    Situation,
    TrafficSituationPredictor,
    vehicle_geometry,
)
from roadtrain.tsp.traffic_forecast import UserForecast, forecast_users

__all__ = [
    "CONSTRAINTS",
    "Candidate",
    "Choice",
    "CostWeights",
    "CycleResult",
    "Manoeuvre",
    "Margins",
    "Situation",
    "TSPConfig",
    "Integrator",
    "TrafficModel",
    "TrafficSituationPredictor",
    "UserForecast",
    "choose",
    "forecast_users",
    "lateral_limit",
    "vehicle_geometry",
]

"""Shipped vehicle-combination parameter sets (YAML), their strict schema, loader and registry.

>>> from roadtrain.parameter_sets import list_combinations, load_combination
>>> "a_double_6x4" in list_combinations()
True
>>> load_combination("a_double_6x4").n_units
4
"""

from __future__ import annotations

from roadtrain.parameter_sets.loader import load_combination, parse_combination
from roadtrain.parameter_sets.registry import list_combinations, shipped_path
from roadtrain.parameter_sets.schema import CombinationSpec, json_schema
from roadtrain.parameter_sets.writer import combination_to_dict, save_combination

__all__ = [
    "CombinationSpec",
    "combination_to_dict",
    "json_schema",
    "list_combinations",
    "load_combination",
    "parse_combination",
    "save_combination",
    "shipped_path",
]

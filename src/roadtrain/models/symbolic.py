"""Packed model arrays as CasADi symbols: a model's *structure* against its run-time parameters.

A combination packs into integer arrays (unit and axle counts, tyre-law codes, steered axles,
locked couplings) and real arrays (masses, positions, tyre coefficients, gravity, resistance).
The integers and the combined-slip code of each tyre select code paths: they are the structure,
kept as numbers so the branches on them fold away. Every other real entry is a run-time
parameter: evaluated on symbols for those, the generic equations give one CasADi graph per
structure that serves every combination of that structure (a payload or geometry sweep builds
nothing after its first member).

Used by the linearisation (:func:`roadtrain.models.linear.linearise`) and the kernel's compiled
fast path (:mod:`roadtrain.sim.fast_rhs`).
"""

from __future__ import annotations

import hashlib
from typing import Any

import numpy as np

from roadtrain.tyre.laws import P_COMBINED_SLIP

__all__ = [
    "STRUCTURAL_TYRE_COLUMNS",
    "parameter_mask",
    "parameter_vector",
    "structure_key",
    "symbolic_arrays",
]

#: Columns of ``tyre_params`` that select code paths (the combined-slip rule): part of the
#: structure. Every other real entry is a run-time parameter.
STRUCTURAL_TYRE_COLUMNS = (P_COMBINED_SLIP,)

#: Position of ``tyre_params`` in the packed arrays (``PackedCombination.arrays()``).
_TYRE_ARRAY = 4


def parameter_mask(index: int, array: np.ndarray) -> np.ndarray | None:
    """``True`` where entry of packed array ``index`` is a run-time parameter; ``None``: none."""
    if array.dtype.kind != "f":
        return None  # integer arrays (axle counts, law codes, steer indices) are structure
    mask = np.ones(array.shape, dtype=bool)
    if index == _TYRE_ARRAY:
        mask[:, list(STRUCTURAL_TYRE_COLUMNS)] = False
    return mask


def parameter_vector(arrays: tuple[np.ndarray, ...]) -> np.ndarray:
    """The run-time parameters of packed ``arrays``: every non-structural real entry, in order."""
    parts = []
    for index, array in enumerate(arrays):
        mask = parameter_mask(index, array)
        if mask is not None:
            parts.append(np.asarray(array, dtype=float)[mask])
    return np.ascontiguousarray(np.concatenate(parts), dtype=float)


def structure_key(arrays: tuple[np.ndarray, ...]) -> str:
    """A digest of the structure of packed ``arrays``: shapes, integer arrays and the
    structural real entries. Two combinations with equal keys share one symbolic graph."""
    digest = hashlib.sha256()
    for index, array in enumerate(arrays):
        digest.update(f"{index}:{array.dtype.str}:{array.shape};".encode())
        mask = parameter_mask(index, array)
        fixed = array if mask is None else np.asarray(array)[~mask]
        digest.update(np.ascontiguousarray(fixed).tobytes())
    return digest.hexdigest()


def symbolic_arrays(arrays: tuple[np.ndarray, ...]) -> tuple[list[Any], Any]:
    """The packed arrays with every run-time parameter a CasADi ``SX`` symbol, and their
    vector ``p`` (in the order of :func:`parameter_vector`).

    Real arrays become numpy object arrays whose entries are scalar symbols (structural entries
    stay floats), so the generic equations index them exactly as they index the numeric arrays.
    """
    import casadi as ca

    symbols: list[Any] = []
    result: list[Any] = []
    for index, array in enumerate(arrays):
        mask = parameter_mask(index, array)
        if mask is None:
            result.append(array)
            continue
        out = np.empty(array.shape, dtype=object)
        flat_out, flat_in, flat_mask = out.reshape(-1), array.reshape(-1), mask.reshape(-1)
        for k in range(array.size):
            if flat_mask[k]:
                flat_out[k] = ca.SX.sym(f"p{len(symbols)}")
                symbols.append(flat_out[k])
            else:
                flat_out[k] = float(flat_in[k])
        result.append(out)
    return result, ca.vertcat(*symbols)

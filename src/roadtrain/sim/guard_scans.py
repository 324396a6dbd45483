"""Compiled single-pass scans of a run's recorded arrays for the validity guards.

:mod:`roadtrain.sim.validity` judges every run; done with numpy, its ~50 array operations over
the samples cost about as much as the kernel run itself. These loops read each recorded block
once (strided views of the kernel's buffers, no copies). Blocks are ``(n_samples, m)``; a sample
counts only where its values are finite (a diverged run is judged on its finite samples).
"""

from __future__ import annotations

import math

import numpy as np

from roadtrain.jit import njit

__all__ = ["peak_abs", "slip_scan", "worst_ratio", "peak_horizontal_acceleration"]


@njit
def peak_abs(block):  # type: ignore[no-untyped-def]
    """Largest ``|value|`` of each column over its finite samples (0 if none)."""
    n_samples, m = block.shape
    peaks = np.zeros(m)
    for t in range(n_samples):
        for j in range(m):
            v = block[t, j]
            if np.isfinite(v) and abs(v) > peaks[j]:
                peaks[j] = abs(v)
    return peaks


@njit
def slip_scan(slip, fz):  # type: ignore[no-untyped-def]
    """Per axle (column) over the samples where slip and load are both finite: ``|S_Y|`` and
    ``max(F_z, 0)`` as ``(m, n_samples)`` rows (0 elsewhere), the mask, the peak ``|S_Y|`` and
    the number of such samples."""
    n_samples, m = slip.shape
    s = np.zeros((m, n_samples))
    f = np.zeros((m, n_samples))
    ok = np.zeros((m, n_samples), dtype=np.bool_)
    peaks = np.zeros(m)
    counts = np.zeros(m, dtype=np.int64)
    for t in range(n_samples):
        for j in range(m):
            a = slip[t, j]
            b = fz[t, j]
            if np.isfinite(a) and np.isfinite(b):
                ok[j, t] = True
                counts[j] += 1
                s[j, t] = abs(a)
                f[j, t] = max(b, 0.0)
                if abs(a) > peaks[j]:
                    peaks[j] = abs(a)
    return s, f, ok, peaks, counts


@njit
def worst_ratio(stiffness, s, f, ok, friction_factor):  # type: ignore[no-untyped-def]
    """Per row: the sample of the largest ``C_alpha |S_Y| / (friction_factor F_z + 1)`` over the
    masked samples, that ratio and the demand ``C_alpha |S_Y|`` [N] there (index -1: none)."""
    rows, n_samples = s.shape
    worst = np.full(rows, -1, dtype=np.int64)
    ratio = np.full(rows, -np.inf)
    demand = np.zeros(rows)
    for r in range(rows):
        for t in range(n_samples):
            if ok[r, t]:
                d = stiffness[r, t] * s[r, t]
                q = d / (friction_factor * f[r, t] + 1.0)
                if q > ratio[r]:
                    ratio[r] = q
                    worst[r] = t
                    demand[r] = d
    return worst, ratio, demand


@njit
def peak_horizontal_acceleration(yaw, ax, ay, masses):  # type: ignore[no-untyped-def]
    """Largest ``|sum_i m_i a_i| / sum_i m_i`` [m/s^2] over the finite samples (-1: none): the
    horizontal acceleration of the combination's centre of mass, unit accelerations rotated
    into earth axes by the unit headings (``yaw``, ``ax``, ``ay``: ``(n_samples, n_units)``)."""
    n_samples, n = yaw.shape
    total = 0.0
    for i in range(n):
        total += masses[i]
    best = -1.0
    for t in range(n_samples):
        fx = 0.0
        fy = 0.0
        for i in range(n):
            c = math.cos(yaw[t, i])
            s = math.sin(yaw[t, i])
            fx += masses[i] * (ax[t, i] * c - ay[t, i] * s)
            fy += masses[i] * (ax[t, i] * s + ay[t, i] * c)
        acc = math.hypot(fx, fy) / total
        if np.isfinite(acc) and acc > best:
            best = acc
    return best

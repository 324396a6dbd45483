"""Plane geometry of the road users' bodies (layer 0: numpy and numba only).

Oriented boxes as float64 rows ``(x, y, heading, length, width)`` and their exact signed gaps by
the separating-axis theorem (:mod:`roadtrain.geometry.boxes`).
"""

from roadtrain.geometry.boxes import (
    BOX_FIELDS,
    OrientedBox,
    as_boxes,
    box_gap,
    box_gap_kernel,
    boxes_overlap,
    boxes_overlap_kernel,
    corners_of_boxes,
    lateral_half_extent,
    lateral_margins,
    min_gaps,
    min_gaps_batch_kernel,
    min_gaps_batch_kernel_parallel,
    min_gaps_batch_trig_kernel,
    min_gaps_kernel,
    nearest_users,
    nearest_users_batch,
    pairwise_gaps,
    pairwise_gaps_kernel,
)

__all__ = [
    "BOX_FIELDS",
    "OrientedBox",
    "as_boxes",
    "box_gap",
    "box_gap_kernel",
    "boxes_overlap",
    "boxes_overlap_kernel",
    "corners_of_boxes",
    "lateral_half_extent",
    "lateral_margins",
    "min_gaps",
    "min_gaps_batch_kernel",
    "min_gaps_batch_kernel_parallel",
    "min_gaps_batch_trig_kernel",
    "min_gaps_kernel",
    "nearest_users",
    "nearest_users_batch",
    "pairwise_gaps",
    "pairwise_gaps_kernel",
]

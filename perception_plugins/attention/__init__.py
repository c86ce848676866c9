"""Attention: the image torque operator (bottom-up) and hand-driven selection (top-down)."""
from .topdown import hand_distance, manipulated, rank_by_hands, skin_mask
from .torque import Fixation, TorqueMap, check_fixation, colour_gradient, edge_tangents, fixations, torque_map

__all__ = ["Fixation", "TorqueMap", "check_fixation", "colour_gradient", "edge_tangents", "fixations", "torque_map",
           "hand_distance", "manipulated", "rank_by_hands", "skin_mask"]

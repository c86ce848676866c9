"""Synthetic manipulation scenes with ground truth, for tests, the demo and the benchmarks.

``render_scene(kind, seed)`` renders one of ``SCENE_KINDS`` (divide, assemble, transfer, deform,
create, consume, kitchen) in memory; ``write_scene(path, kind, seed)`` writes the video plus a
``.json`` ground truth (and optionally a ``.masks.npz``); ``render_kitchen_episode(path, seed)``
writes the two-handed kitchen episode (grasp knife, grasp cucumber, cut, release) and returns
its ``GroundTruth`` with triplets, events and per-frame hand boxes and grasp types.
"""
from __future__ import annotations

from ..lazy import lazy_exports

# The code lives in .episode (rendering: OpenCV, numpy); names are imported on first use so that
# registering ``mirror synth`` stays cheap.
_EXPORTS = {**dict.fromkeys(("SCENE_KINDS", "Rendered", "render_scene", "write_scene", "load_masks",
                             "render_kitchen_episode"), ".episode"),
            **dict.fromkeys(("GroundTruth", "Event", "HandTruth", "load_ground_truth"), ".groundtruth"),
            "SceneOptions": ".scenes"}
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

__all__ = ["SCENE_KINDS", "SceneOptions", "Rendered", "render_scene", "write_scene",
           "render_kitchen_episode", "GroundTruth", "Event", "HandTruth", "load_ground_truth"]

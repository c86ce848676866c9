"""Consequence detection from video (SPEC §6): Visual Semantic Graphs over tracked segments and
the six consequences DIVIDE, ASSEMBLE, CREATE, CONSUME, TRANSFER, DEFORM.

``detect_consequences(source)`` runs the whole pipeline (video → tracker → VSG → measures →
decisions); ``stream_consequences`` yields them while the video is read; ``ConsequencesPlugin``
is the ``consequences`` perception plugin. The names are imported on first use (the package
itself imports nothing heavy).
"""
from ..lazy import lazy_exports

_EXPORTS = {
    "KINDS": ".detector", "DetectorConfig": ".detector", "FrameMeasures": ".detector", "decide": ".detector",
    "measure": ".detector",
    "ConsequenceStream": ".pipeline", "PipelineResult": ".pipeline", "detect_consequences": ".pipeline",
    "run_pipeline": ".pipeline", "stream_consequences": ".pipeline",
    "ConsequencesPlugin": ".plugin",
    "build_graph": ".vsg", "contour_distance": ".vsg", "correspondence": ".vsg",
}
__all__ = ["KINDS", "ConsequenceStream", "ConsequencesPlugin", "DetectorConfig", "FrameMeasures", "PipelineResult",
           "build_graph", "contour_distance", "correspondence", "decide", "detect_consequences", "measure",
           "run_pipeline", "stream_consequences"]
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

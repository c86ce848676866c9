"""Consequence detection from video (SPEC §6): Visual Semantic Graphs over tracked segments and
the six consequences DIVIDE, ASSEMBLE, CREATE, CONSUME, TRANSFER, DEFORM.

``detect_consequences(source)`` runs the whole pipeline (video → tracker → VSG → measures →
decisions); ``ConsequencesPlugin`` is the ``consequences`` perception plugin.
"""
from .detector import KINDS, DetectorConfig, FrameMeasures, decide, measure
from .pipeline import PipelineResult, detect_consequences, run_pipeline, stream_consequences
from .plugin import ConsequencesPlugin
from .vsg import build_graph, contour_distance, correspondence

__all__ = ["KINDS", "DetectorConfig", "FrameMeasures", "decide", "measure", "PipelineResult",
           "detect_consequences", "run_pipeline", "stream_consequences", "ConsequencesPlugin", "build_graph", "contour_distance",
           "correspondence"]

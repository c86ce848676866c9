"""mirror's reasoning engine: the typed λ-calculus, CCG semantics, MACFG syntax and ASP reasoning.

Pure Python plus clingo: importing ``reasoner`` never imports torch or OpenCV.
"""
from .errors import MirrorError

__all__ = ["MirrorError"]
__version__ = "0.1.0"

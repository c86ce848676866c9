"""mirror's reasoning engine: the typed λ-calculus, CCG semantics, MACFG syntax and ASP reasoning.

Pure Python plus clingo: importing ``reasoner`` never imports torch or OpenCV.
The one obvious entry point is ``reasoner.Mind`` (observe, query, plan, execute, learn).
"""
from .errors import MirrorError

__all__ = ["MirrorError", "Mind"]
__version__ = "0.1.0"


def __getattr__(name):  # Mind is imported on first use: ``import reasoner`` stays light
    if name == "Mind":
        from .mind import Mind
        return Mind
    raise AttributeError(f"module 'reasoner' has no attribute {name!r}")

"""Baxter executor (issue 11): commands → arm motion on a simulated or real Baxter.

``BaxterExecutor`` is registered as ``baxter`` under ``mirror.executors``; ``Feasibility`` is
the planner's hook (``reasoner.axioms.plan(..., feasible=Feasibility(scene))``). The heavy
parts (torch, pytorch-kinematics) load on first use.
"""
from .executor import BaxterExecutor

__all__ = ["BaxterExecutor", "Feasibility"]


def __getattr__(name):
    if name == "Feasibility":
        from .feasibility import Feasibility
        return Feasibility
    raise AttributeError(name)

"""Reasoning beyond observation and planning toward goals, on clingo (SPEC §5).

``World`` deduces an episode's states with hidden facts and their reasons; ``plan`` finds
shortest plans by incremental solving; ``Domain`` holds the action schemas compiled from a
lexicon and the axioms; ``to_pddl`` exports a planning problem for classical planners.
"""
from .compiler import ActionSchema, Atom, AxiomRule, compile_action, compile_axiom, compile_goal
from .domain import Domain, read_axioms
from .planner import PlanResult, plan
from .world import Fact, Observed, State, World, observations_from_semantics, observations_from_triplets

__all__ = ["ActionSchema", "Atom", "AxiomRule", "compile_action", "compile_axiom", "compile_goal",
           "Domain", "read_axioms", "PlanResult", "plan", "Fact", "Observed", "State", "World",
           "observations_from_semantics", "observations_from_triplets"]

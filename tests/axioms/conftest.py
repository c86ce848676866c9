import sys
from pathlib import Path

import pytest

# The independent Python model of the planning domain (axioms_model.py) is shared by the
# planner and PDDL tests; pytest runs with --import-mode=importlib, so make it importable.
sys.path.insert(0, str(Path(__file__).parent))

from reasoner.axioms import Domain, compile_action

# The action meanings of SPEC Table 6.1 (base forms), written as the seed lexicon writes them.
MEANINGS = {
    "Cut": r"\y.\x.cut(x,y) -> divided(y)",
    "Put_on_top": r"\y.\x.put_on_top(x,y) -> on_top(x,y) & moved(x)",
    "Take_down": r"\y.\x.take_down(x,y) -> -connected(x,y) & moved(x)",
    "Hide": r"\y.\x.hide(x,y) -> contained(x,y) & moved(x)",
    "Push": r"\y.\x.push(x,y) -> moved(y)",
    "Uncover": r"\y.\x.uncover(x,y) -> appear(y) & moved(x)",
    "Stir": r"\y.\x.stir(x,y)",
}


@pytest.fixture(scope="session")
def kitchen():
    return Domain(actions=tuple(compile_action(m, w) for w, m in MEANINGS.items()))

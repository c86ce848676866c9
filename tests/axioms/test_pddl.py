"""Classical planners as oracles on the exported PDDL: Fast Downward (up-fast-downward's
binary; A* with LM-cut on STRIPS, A* blind on the derived-predicate domain, since LM-cut does not
support axioms) and pyperplan (breadth-first search, STRIPS). Our plan length must equal theirs,
and plans replay through our deduction (theirs too)."""
import random
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from reasoner.axioms import Domain, plan
from reasoner.axioms.pddl import to_pddl, write_pddl
from reasoner.axioms.planner import replay
from reasoner.errors import ReasoningError

from axioms_model import fmt, random_problem

NAMES = ["cut", "put_on_top", "take_down", "hide", "push"]
OBJECTS = ["knife", "cup", "bowl", "plate", "ball", "box"]


def fast_downward():
    try:
        import up_fast_downward
    except ImportError:
        return None
    fd = Path(up_fast_downward.__file__).parent / "downward" / "fast-downward.py"
    return fd if fd.exists() else None


def run_fd(folder: Path, search: str) -> list[str]:
    fd = fast_downward()
    out = folder / "fd.plan"
    proc = subprocess.run([sys.executable, str(fd), "--plan-file", str(out), str(folder / "domain.pddl"),
                           str(folder / "problem.pddl"), "--search", search],
                          capture_output=True, text=True, timeout=120, cwd=folder)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    return [l.strip() for l in out.read_text().splitlines() if l.startswith("(")]


def run_pyperplan(folder: Path) -> list[str]:
    import logging
    from pyperplan.planner import search_plan
    from pyperplan.search import breadth_first_search
    logging.disable(logging.INFO)
    try:
        sol = search_plan(str(folder / "domain.pddl"), str(folder / "problem.pddl"), breadth_first_search, None)
    finally:
        logging.disable(logging.NOTSET)
    assert sol is not None
    return [op.name for op in sol]


def asp_action(pddl_step: str) -> str:
    name, *args = pddl_step.strip("()").split()
    return f"{name}({','.join(args)})" if args else name


def problem(seed, n_max, facts_max, strips=False):
    rng = random.Random(seed)
    n = rng.randint(2, n_max) if n_max > 1 else 1
    objects, goal = random_problem(rng, max(n, 2), NAMES)
    if strips:  # without axioms nothing makes `connected` true
        goal = [f for f in goal if f[0] != "connected"] or [("divided", objects[0])]
    goal = sorted(goal)[:facts_max]
    return objects[:max(n, 2)], " & ".join(fmt(f) for f in goal)


@pytest.fixture(scope="module")
def domain(kitchen):
    return Domain(actions=tuple(a for a in kitchen.actions if a.name in NAMES))


@pytest.mark.parametrize("seed", range(6))
def test_pyperplan_and_fast_downward_on_strips(domain, tmp_path, seed):
    bare = replace(domain, thesis=False, commonsense=False)
    objects, goal = problem(100 + seed, 5, 4, strips=True)
    ours = plan(bare, goal, objects=objects)
    write_pddl(tmp_path, bare, goal, objects=objects, flavour="strips")
    theirs = run_pyperplan(tmp_path)
    assert ours.steps == len(theirs)
    assert replay(bare, [asp_action(s) for s in theirs]).holds(goal) == [{}]
    assert replay(bare, ours.actions[0]).holds(goal) == [{}]
    if fast_downward():
        assert len(run_fd(tmp_path, "astar(lmcut())")) == ours.steps


@pytest.mark.parametrize("seed", range(6))
def test_fast_downward_with_derived_predicates(domain, tmp_path, seed):
    if not fast_downward():
        pytest.skip("up-fast-downward is not installed (pip install .[test])")
    objects, goal = problem(200 + seed, 4, 4)
    ours = plan(domain, goal, objects=objects)
    write_pddl(tmp_path, domain, goal, objects=objects)
    theirs = run_fd(tmp_path, "astar(blind())")
    assert ours.steps == len(theirs)
    assert replay(domain, [asp_action(s) for s in theirs]).holds(goal) == [{}]
    assert replay(domain, ours.actions[0]).holds(goal) == [{}]


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(4))
def test_fast_downward_larger_problems(domain, tmp_path, seed):
    if not fast_downward():
        pytest.skip("up-fast-downward is not installed")
    objects, goal = problem(300 + seed, 6, 4)
    ours = plan(domain, goal, objects=objects, time_limit=60)
    write_pddl(tmp_path, domain, goal, objects=objects)
    assert ours.steps == len(run_fd(tmp_path, "astar(blind())"))


def test_axioms_through_fast_downward_hand_picked(domain, tmp_path):
    if not fast_downward():
        pytest.skip("up-fast-downward is not installed")
    # only the axioms make this short: A3 divides what the box holds; A4 puts it on the plate
    init = ["contained(box,ball)"]
    goal = "divided(ball) & on_top(ball,plate) & moved(ball)"
    ours = plan(domain, goal, init=init, objects=["knife", "plate"])
    write_pddl(tmp_path, domain, goal, init=init, objects=["knife", "plate"])
    theirs = run_fd(tmp_path, "astar(blind())")
    assert ours.steps == len(theirs)
    assert replay(domain, [asp_action(s) for s in theirs], init).holds(goal) == [{}]


def test_riders_through_fast_downward(domain, tmp_path):
    """Lifting carries what stands on a thing (body.toml's rider conditions) in the export too:
    with the lid on the pot, the pot cannot push the lid off (it lifts it), so FD's optimum is
    ours, 4 (another thing pushes the lid off), not 3 (grasp pot, push(pot,lid), hide(pot,egg))."""
    if not fast_downward():
        pytest.skip("up-fast-downward is not installed")
    init, goal, objects = ["on_top(lid,pot)"], "-on_top(lid,pot) & contained(pot,egg)", ["lid", "pot", "egg", "bowl"]
    ours = plan(domain, goal, init=init, objects=objects, optimal=True)
    write_pddl(tmp_path, domain, goal, init=init, objects=objects)
    theirs = run_fd(tmp_path, "astar(blind())")
    assert len(theirs) == ours.steps == 4, theirs
    assert "(push pot lid)" not in theirs
    assert replay(domain, [asp_action(s) for s in theirs], init).holds(goal) == [{}]


def test_export_refusals(domain):
    with pytest.raises(ReasoningError, match="strips flavour has no derived"):
        to_pddl(domain, "divided(ball)", flavour="strips")
    bare = replace(domain, thesis=False, commonsense=False)
    with pytest.raises(ReasoningError, match="ground positive"):
        to_pddl(bare, "-divided(ball)", objects=["knife"], flavour="strips")
    with pytest.raises(ReasoningError, match="ASP"):
        to_pddl(replace(domain, asp=(("x.lp", "a."),)), "divided(ball)")
    dom, prob = to_pddl(domain, "exists x.on_top(x,plate) | divided(ball)", objects=["knife"])
    assert ":derived-predicates" in dom and "(exists (?x - thing) (on_top ?x plate))" in prob

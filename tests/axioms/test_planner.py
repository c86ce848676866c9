"""Planning: optimal length against a breadth-first search written here, the robot's body,
the feasibility hook, time and horizon limits, several plans, determinism, replay validity."""
import random
from collections import deque
from itertools import permutations

import pytest

from reasoner.axioms import Domain, plan
from reasoner.axioms.planner import replay
from reasoner.errors import InconsistencyError, PlanningError

HANDS = ("left_hand", "right_hand")


# ----------------------------------------------------------------- an independent model in Python

def closure(prim):
    """Derived facts: A1-A4 and on_top -> connected, to a fixpoint."""
    facts = set(prim)
    while True:
        new = set()
        cont = [f[1:] for f in facts if f[0] == "contained"]
        on = [f[1:] for f in facts if f[0] == "on_top"]
        for y, x in cont:
            for z, y2 in on:
                if y2 == y:
                    new.add(("on_top", z, x))            # A1
            for z, y2 in cont:
                if y2 == y:
                    new.add(("contained", z, x))         # A2
            if ("divided", y) in facts:
                new.add(("divided", x))                  # A3
            for y2, z in on:
                if y2 == y:
                    new.add(("on_top", x, z))            # A4
        for x, y in on:
            new.add(("connected", x, y))
        if new <= facts:
            return frozenset(facts)
        facts |= new


def consistent(facts):
    import networkx as nx
    for pred in ("on_top", "contained"):
        g = nx.DiGraph([f[1:] for f in facts if f[0] == pred])
        if any(a == b for a, b in g.edges) or not nx.is_directed_acyclic_graph(g):
            return False
    return True


EFFECTS = {  # name -> (adds, dels) over argument positions
    "cut": ([("divided", 1)], []),
    "put_on_top": ([("on_top", 0, 1), ("moved", 0)], []),
    "take_down": ([("moved", 0)], [("connected", 0, 1)]),
    "hide": ([("contained", 0, 1), ("moved", 0)], []),
}


def successors(prim, objects, names):
    full = closure(prim)
    held = {f[2] for f in prim if f[0] == "holding"}
    busy = {f[1] for f in prim if f[0] == "holding"}
    for h in HANDS:
        for o in objects:
            if h not in busy and o not in held:
                yield ("grasp", h, o), prim | {("holding", h, o)}
            if ("holding", h, o) in prim:
                yield ("ungrasp", h, o), prim - {("holding", h, o)}
    for name in names:
        adds, dels = EFFECTS[name]
        for x, y in permutations(objects, 2):
            if x not in held:
                continue
            args = (x, y)
            add = {(p, *(args[i] for i in ix)) for p, *ix in adds}
            dele = {(p, *(args[i] for i in ix)) for p, *ix in dels}
            dele |= {("on_top", f[1], f[2]) for f in dele if f[0] == "connected" and ("on_top", f[1], f[2]) in prim}
            if ("moved", x) in add or ("moved", y) in add:
                movers = [a[1] for a in add if a[0] == "moved"]
                add |= {("moved", f[2]) for f in full if f[0] == "contained" and f[1] in movers}
            if add & dele:
                continue
            nxt = (prim - dele) | add
            after = closure(nxt)
            if not consistent(after) or any(f in after for f in dele):
                continue
            yield (name, x, y), frozenset(nxt)


def bfs(init, objects, names, goal, limit=8):
    start = frozenset(init)
    frontier, seen = deque([(start, 0)]), {start}
    while frontier:
        state, d = frontier.popleft()
        if goal <= closure(state):
            return d
        if d == limit:
            continue
        for _, nxt in successors(state, objects, names):
            if nxt not in seen:
                seen.add(nxt)
                frontier.append((nxt, d + 1))
    return None


def fmt(f):
    return f"{f[0]}({','.join(f[1:])})"


def random_problem(rng, n_objects, names):
    objects = ["knife", "cup", "bowl", "plate", "ball", "box"][:n_objects]
    state, seen = frozenset(), []
    for _ in range(rng.randint(3, 6)):
        options = sorted(successors(state, objects, names), key=str)
        if not options:
            break
        _, state = rng.choice(options)
        seen.append(state)
    facts = sorted(f for f in closure(state) if f[0] != "holding")
    if not facts:  # only grasps so far: cut with what is held
        return random_problem(rng, n_objects, names)
    goal = frozenset(rng.sample(facts, min(len(facts), rng.randint(1, 3)))) if facts else frozenset()
    return objects, goal


@pytest.mark.parametrize("seed", range(8))
def test_plan_length_equals_breadth_first_search(kitchen, seed):
    rng = random.Random(seed)
    names = ["cut", "put_on_top", "take_down", "hide"]
    domain = Domain(actions=tuple(a for a in kitchen.actions if a.name in names))
    objects, goal = random_problem(rng, rng.randint(2, 3), names)
    if not goal:
        pytest.skip("random walk produced no fact")
    text = " & ".join(fmt(f) for f in sorted(goal))
    result = plan(domain, text, objects=objects)
    assert result.steps == bfs((), objects, names, set(goal))
    world = replay(domain, result.actions[0])
    assert world.holds(text) == [{}]


def test_simple_plan_uses_the_body(kitchen):
    r = plan(kitchen, "divided(cucumber)", objects=["knife", "cucumber"], actions=["cut"])
    assert [str(c) for c in r.plan.commands] == ["Grasp_PoS(LeftHand, knife)", "Cut(knife, cucumber)"]
    assert r.steps == 2 and r.optimal


def test_four_fact_goal_is_optimal_and_valid(kitchen):
    goal = "divided(cucumber) & on_top(cucumber,plate) & moved(knife) & -connected(cup,bowl)"
    r = plan(kitchen, goal, init=["on_top(cup,bowl)"], objects=["knife"], time_limit=60)
    world = replay(kitchen, r.actions[0], init=["on_top(cup,bowl)"])
    assert world.holds(goal) == [{}]
    shorter = plan(kitchen, goal, init=["on_top(cup,bowl)"], objects=["knife"], horizon=r.steps, time_limit=60)
    assert shorter.steps == r.steps
    with pytest.raises(PlanningError, match="at most"):
        plan(kitchen, goal, init=["on_top(cup,bowl)"], objects=["knife"], horizon=r.steps - 1)


def test_hands_hold_one_object_each(kitchen):
    # three tools needed, two hands: something must be put down in between.
    goal = "divided(apple) & divided(pear) & divided(plum)"
    r = plan(kitchen, goal, objects=["knife", "cleaver", "saw"], actions=["cut"])
    held = {}
    for c in r.plan.commands:
        if c.action == "Grasp":
            assert c.args[0] not in held, "a hand holds at most one object"
            held[c.args[0]] = c.args[1]
        elif c.action == "Ungrasp":
            assert held.pop(c.args[0]) == c.args[1]
        else:
            assert c.args[0] in held.values(), "the tool must be held"
    assert r.steps == 4  # grasp one tool, then cut all three with it


def test_initial_holding_and_ungrasp(kitchen):
    init = ["holding(left_hand,knife)", "holding(right_hand,cup)"]
    r = plan(kitchen, "divided(bread) & on_top(bowl,plate)", init=init, objects=["bowl"],
             actions=["cut", "put_on_top"])
    cmds = [str(c) for c in r.plan.commands]
    assert r.steps == 4 and any(c.startswith("Ungrasp(") for c in cmds)
    assert replay(kitchen, r.actions[0], init).holds("divided(bread) & on_top(bowl,plate)") == [{}]


def test_goal_already_true_and_goal_through_axioms(kitchen):
    assert plan(kitchen, "contained(box,ball)", init=["contained(box,ball)"]).steps == 0
    goal = "divided(ball) & divided(box)"
    r = plan(kitchen, goal, init=["contained(box,ball)"], objects=["knife"], actions=["cut"])
    assert [str(c) for c in r.plan.commands] == ["Grasp_PoP(LeftHand, ball)", "Cut(ball, box)"]  # A3 divides the ball
    blind = Domain(actions=kitchen.actions, thesis=False)
    assert plan(blind, goal, init=["contained(box,ball)"], objects=["knife"], actions=["cut"]).steps == 3


def test_feasibility_hook_is_consulted(kitchen):
    asked = []

    def left_arm_cannot_reach_knife(cmd):
        asked.append(str(cmd))
        return not (cmd.action == "Grasp" and cmd.args == ("LeftHand", "knife"))

    r = plan(kitchen, "divided(cucumber)", objects=["knife", "cucumber"], actions=["cut"],
             feasible=left_arm_cannot_reach_knife)
    assert "Grasp_PoS(LeftHand, knife)" in asked
    assert "Grasp_PoS(LeftHand, knife)" not in [str(c) for c in r.plan.commands]
    assert r.steps == 2


def test_several_plans_and_determinism(kitchen):
    a = plan(kitchen, "divided(cucumber)", objects=["knife", "cucumber"], actions=["cut"], n_plans=3)
    b = plan(kitchen, "divided(cucumber)", objects=["knife", "cucumber"], actions=["cut"], n_plans=3)
    assert a.actions == b.actions
    # only two shortest plans exist: either hand takes the knife; the least comes first
    assert a.actions == (("grasp(left_hand,knife)", "cut(knife,cucumber)"),
                         ("grasp(right_hand,knife)", "cut(knife,cucumber)"))
    c = plan(kitchen, "divided(cucumber) | divided(knife)", objects=["knife", "cucumber"], actions=["cut"], n_plans=9)
    assert list(c.actions) == sorted(c.actions) and len(c.actions) == 4


def test_time_limit_is_honoured(kitchen):
    goal = " & ".join(f"on_top(o{i},o{i + 1})" for i in range(1, 7)) + " & divided(o9) & contained(o8,o2)"
    goal = goal.replace("o", "thing")
    with pytest.raises(PlanningError, match="no plan within 0.5 s"):
        plan(kitchen, goal, time_limit=0.5)


def test_inconsistent_initial_state_and_impossible_goal(kitchen):
    with pytest.raises(InconsistencyError):
        plan(kitchen, "divided(cup)", init=["contained(cup,bowl)", "contained(bowl,cup)"])
    with pytest.raises(PlanningError, match="at most 3 steps"):
        plan(kitchen, "on_top(cup,cup)", horizon=3)

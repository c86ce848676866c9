"""Planning: optimal length against a breadth-first search written here, the robot's body,
the feasibility hook, time and horizon limits, several plans, determinism, replay validity."""
import random
import pytest

from reasoner.axioms import Domain, plan
from reasoner.axioms.planner import replay
from reasoner.errors import InconsistencyError, PlanningError

from axioms_model import bfs, fmt, random_problem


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
    # (the objects were once renamed with goal.replace("o", "thing"), which made the fluents
    # nonsense too: "thingn_tthingp"; a goal fluent nothing produces is now refused at once)
    goal = " & ".join(f"on_top(thing{i},thing{i + 1})" for i in range(1, 7)) + " & divided(thing9) & contained(thing8,thing2)"
    with pytest.raises(PlanningError, match="no plan within 0.5 s"):
        plan(kitchen, goal, time_limit=0.5)


def test_inconsistent_initial_state_and_impossible_goal(kitchen):
    with pytest.raises(InconsistencyError):
        plan(kitchen, "divided(cup)", init=["contained(cup,bowl)", "contained(bowl,cup)"])
    with pytest.raises(PlanningError, match="at most 3 steps"):
        plan(kitchen, "on_top(cup,cup)", horizon=3)


def test_plan_as_macfg_trees(kitchen):
    from reasoner.axioms.planner import plan_trees
    r = plan(kitchen, "divided(cucumber)", objects=["knife", "cucumber"], actions=["cut"])
    penn = [f.to_penn() for f in plan_trees(r.plan)]
    # grasp, cut (the tool's hand phrase acting on the cucumber), and the cut finished again
    assert penn[0] == "(HP (H LeftHand) (AP (A Grasp1) (O knife)))"
    assert penn[1] == "(HP (HP (H LeftHand) (AP (A Grasp1) (O knife))) (AP (A Cut1) (O cucumber)))"

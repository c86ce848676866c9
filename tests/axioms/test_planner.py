"""Planning: optimal length against a breadth-first search written here, the robot's body,
the feasibility hook, time and horizon limits, several plans, determinism, replay validity."""
import random

import pytest
from axioms_model import bfs, fmt, random_problem

from reasoner.axioms import Domain, plan
from reasoner.axioms.planner import replay
from reasoner.errors import InconsistencyError, PlanningError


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
    # A3 divides the ball; the ball is no tool for cutting the box, which stands over it and would
    # be lifted with it (body.toml: patient_off_tool)
    assert [str(c) for c in r.plan.commands] == ["Grasp_PoS(LeftHand, knife)", "Cut(knife, box)"]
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


# --------------------------------------------------------------------------- the fast planner

@pytest.mark.parametrize("seed", range(6))
def test_fast_plan_is_valid_and_as_short_as_breadth_first_search(kitchen, seed):
    rng = random.Random(100 + seed)
    names = ["cut", "put_on_top", "take_down", "hide"]
    domain = Domain(actions=tuple(a for a in kitchen.actions if a.name in names))
    objects, goal = random_problem(rng, 3, names)
    if not goal:
        pytest.skip("random walk produced no fact")
    text = " & ".join(fmt(f) for f in sorted(goal))
    fast = plan(domain, text, objects=objects, optimal=False)
    assert fast.optimal is False
    assert replay(domain, fast.actions[0]).holds(text) == [{}]
    # on problems this small the budgeted minimisation finds the proven optimum
    assert fast.steps == bfs((), objects, names, set(goal))


def test_fast_plan_grounds_only_relevant_objects_and_is_deterministic(kitchen):
    clutter = [f"thing{i}" for i in range(25)]
    goal = "divided(cucumber) & on_top(cucumber,plate)"
    a = plan(kitchen, goal, objects=["knife", *clutter], optimal=False)
    b = plan(kitchen, goal, objects=["knife", *clutter], optimal=False)
    assert a.actions == b.actions
    # the goal's objects and one blank object (a tool) of the 27, not all of them
    assert {"cucumber", "plate"} <= set(a.objects) and len(a.objects) <= 4
    assert a.steps == plan(kitchen, goal, objects=["knife"], optimal=True).steps == 4
    held = {}
    for c in a.plan.commands:   # the body's rules hold in the canonical sequence
        if c.action == "Grasp":
            assert c.args[0] not in held
            held[c.args[0]] = c.args[1]
        elif c.action == "Ungrasp":
            assert held.pop(c.args[0]) == c.args[1]
        else:
            assert c.args[0] in held.values()


def test_fast_plan_keeps_objects_the_initial_state_links_to_the_goal(kitchen):
    # the tomato is in the bowl: putting the bowl on the plate puts the tomato there (A4)
    init = ["contained(bowl,tomato)"]
    r = plan(kitchen, "on_top(tomato,plate)", init=init, objects=["cup", "spoon", "thing1", "thing2"],
             optimal=False)
    assert "bowl" in r.objects and r.steps == 2
    assert replay(kitchen, r.actions[0], init).holds("on_top(tomato,plate)") == [{}]


def test_fast_plan_respects_causal_a3(kitchen):
    # hiding the tomato in a bread already cut divides nothing: the tomato must be cut itself
    r = plan(kitchen, "contained(bread,tomato) & divided(tomato)", init=["divided(bread)"],
             objects=["knife", "thing1", "thing2", "thing3", "thing4"], optimal=False)
    assert replay(kitchen, r.actions[0], ["divided(bread)"]).holds("contained(bread,tomato) & divided(tomato)") == [{}]
    assert r.steps == plan(kitchen, "contained(bread,tomato) & divided(tomato)", init=["divided(bread)"],
                           objects=["knife"], optimal=True).steps


def test_auto_mode_uses_the_prover_for_small_scenes(kitchen):
    r = plan(kitchen, "divided(cucumber)", objects=["knife", "cucumber"], actions=["cut"])
    assert r.optimal is True
    big = plan(kitchen, "divided(cucumber)", objects=["knife", "cucumber", *[f"thing{i}" for i in range(8)]],
               actions=["cut"])
    assert big.optimal is False and big.steps == 2


# --------------------------------------------------------------------------- time limits (issue 21 §2)

@pytest.mark.parametrize("bad", [-1, 0, float("nan"), "soon", True])
def test_bad_time_limits_are_bad_input_not_a_failed_search(kitchen, bad):
    from reasoner.errors import ReasoningError
    with pytest.raises(ReasoningError) as info:
        plan(kitchen, "divided(cucumber)", objects=["knife"], time_limit=bad)
    assert not isinstance(info.value, PlanningError)
    assert "time limit" in info.value.message


def test_infinite_time_limit_means_none(kitchen):
    assert plan(kitchen, "divided(cucumber)", objects=["knife"], time_limit=float("inf")).steps == 2
    assert plan(kitchen, "divided(cucumber)", objects=["knife"], time_limit="inf").steps == 2


def test_grounding_that_cannot_end_in_time_is_not_started(kitchen):
    # 300 objects: the prover's ground actions alone took 40 s (issue 21 §2); refused beforehand
    objects = [f"thing{i}" for i in range(300)]
    with pytest.raises(PlanningError, match=r"no plan within 0\.5 s \(time limit reached at horizon 0: grounding"):
        plan(kitchen, "divided(thing1) & on_top(thing1,thing2)", objects=objects, time_limit=0.5, optimal=True)
    # the fast planner grounds only the relevant objects and plans within the limit
    r = plan(kitchen, "divided(thing1) & on_top(thing1,thing2)", objects=objects, time_limit=30, optimal=False)
    assert r.steps == 4 and len(r.objects) <= 4


def test_progress_reports_each_horizon(kitchen):
    lines = []
    plan(kitchen, "divided(cucumber) & on_top(cucumber,plate)", objects=["knife"], progress=lines.append)
    assert lines[0].startswith("horizon 0:") and any(l.startswith("horizon 4:") for l in lines)
    fast = []
    plan(kitchen, "divided(cucumber)", objects=["knife", *[f"thing{i}" for i in range(8)]], optimal=False,
         progress=fast.append)
    assert any("first plan" in l for l in fast)


def test_fast_plan_that_does_not_replay_falls_back_to_the_prover(kitchen, monkeypatch):
    from reasoner.axioms import planner
    monkeypatch.setattr(planner, "_replays", lambda *a, **k: False)
    r = plan(kitchen, "divided(cucumber)", objects=["knife", "cucumber", *[f"thing{i}" for i in range(8)]],
             actions=["cut"], optimal=False)
    assert r.optimal is True and r.steps == 2   # never an unchecked plan

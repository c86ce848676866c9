"""A move ends the mover's support (commonsense.lp, move_ends_support): what moves leaves what it
stood on and what held it, unless that moves too or the step puts it there again; what stands on
or in the mover rides along. Deduction, planning (prover and fast planner), the Python oracle and
the PDDL export agree."""
from collections import deque

import pytest
from axioms_model import closure, successors
from test_pddl import asp_action, fast_downward, run_fd

from reasoner.axioms import World, plan
from reasoner.axioms.pddl import write_pddl
from reasoner.axioms.planner import replay

PUT = "put_on_top({x},{y}) -> on_top({x},{y}) & moved({x})"
BOWL = ["contained(bowl,cucumber)"]
# the cucumber in the bowl must end on the tray, and not (any longer) on the plate
GOAL = "on_top(cucumber,tray) & -on_top(cucumber,plate)"


def put(x, y):
    return PUT.format(x=x, y=y)


def test_plate_then_tray_ends_the_old_support_in_deduction():
    w = World.from_semantics([put("bowl", "plate"), put("bowl", "tray")], init=BOWL)
    assert "on_top(cucumber,plate)" in w.state(1)                      # A4 while the bowl is there
    assert "on_top(bowl,plate)" not in w.final and "on_top(cucumber,plate)" not in w.final
    assert "on_top(bowl,tray)" in w.final and "on_top(cucumber,tray)" in w.final
    assert "contained(bowl,cucumber)" in w.final                       # the content rode along
    assert "on_top(bowl,plate)" not in w.primitive(2)


def test_what_stands_on_the_mover_rides_along_and_a_repeated_put_is_no_contradiction():
    w = World.from_semantics([put("cup", "bowl"), "push(hand,bowl) -> moved(bowl)", put("cup", "bowl")])
    assert "on_top(cup,bowl)" in w.state(2) and "on_top(cup,bowl)" in w.final


def test_moving_the_content_alone_leaves_the_container():
    w = World.from_semantics(["push(knife,cucumber) -> moved(cucumber)"], init=BOWL + ["on_top(bowl,plate)"])
    assert "contained(bowl,cucumber)" not in w.final and "on_top(cucumber,plate)" not in w.final
    assert "on_top(bowl,plate)" in w.final


def test_the_support_ends_only_with_the_commonsense_axioms():
    from reasoner.axioms import Domain
    w = World.from_semantics([put("bowl", "plate"), put("bowl", "tray")], domain=Domain(commonsense=False))
    assert "on_top(bowl,plate)" in w.final      # the thesis's axioms alone: inertia, as before


def _oracle_length(init, objects, names, pos, neg, limit=8):
    """Breadth-first search in the Python model, with negative goal facts."""
    start = frozenset(init)
    frontier, seen = deque([(start, 0)]), {start}
    while frontier:
        state, d = frontier.popleft()
        full = closure(state)
        if pos <= full and not (neg & full):
            return d
        if d < limit:
            for _, nxt in successors(state, objects, names):
                if nxt not in seen:
                    seen.add(nxt)
                    frontier.append((nxt, d + 1))
    return None


@pytest.mark.parametrize("optimal", [True, False])
def test_a_goal_off_the_old_support_is_planned_as_the_oracle_says(kitchen, optimal):
    init = BOWL + ["on_top(bowl,plate)"]
    names = ["put_on_top", "take_down", "push"]
    r = plan(kitchen, GOAL, init=init, objects=["bowl", "cucumber", "plate", "tray"], actions=names,
             optimal=optimal, time_limit=60)
    world = replay(kitchen, r.actions[0], init)
    assert world.holds(GOAL) == [{}]
    moved = r.actions[0][-1]   # put_on_top(bowl,tray), or the cucumber out of the bowl onto the tray
    assert moved in ("put_on_top(bowl,tray)", "put_on_top(cucumber,tray)")
    left = "on_top(bowl,plate)" if moved.startswith("put_on_top(bowl") else "contained(bowl,cucumber)"
    assert left not in world.final and "on_top(cucumber,plate)" not in world.final
    prim = {("contained", "bowl", "cucumber"), ("on_top", "bowl", "plate")}
    expected = _oracle_length(prim, ["bowl", "cucumber", "plate", "tray"], names,
                              {("on_top", "cucumber", "tray")}, {("on_top", "cucumber", "plate")})
    assert expected == 2 and r.steps == expected    # a grasp and a put


def test_two_moves_of_one_thing_are_not_one_parallel_step(kitchen):
    # put the cup on the plate, then on the tray: only the last support holds, so the fast planner
    # may not do both puts in one step (they would leave the cup on both)
    goal = "on_top(cup,tray) & moved(cup) & -on_top(cup,plate)"
    init = ["on_top(cup,plate)"]
    r = plan(kitchen, goal, init=init, objects=["cup", "plate", "tray"], actions=["put_on_top"],
             optimal=False, time_limit=60)
    assert replay(kitchen, r.actions[0], init).holds(goal) == [{}] and r.steps == 2


def test_fast_downward_agrees_on_the_plate_then_tray_goal(kitchen, tmp_path):
    if not fast_downward():
        pytest.skip("up-fast-downward is not installed (pip install .[test])")
    from reasoner.axioms import Domain
    domain = Domain(actions=tuple(a for a in kitchen.actions if a.name in ("put_on_top", "push")))
    init = BOWL + ["on_top(bowl,plate)"]
    objects = ["bowl", "cucumber", "plate", "tray"]
    ours = plan(domain, GOAL, init=init, objects=objects)
    write_pddl(tmp_path, domain, GOAL, init=init, objects=objects)
    theirs = run_fd(tmp_path, "astar(blind())")
    assert ours.steps == len(theirs) == 2
    assert replay(domain, [asp_action(s) for s in theirs], init).holds(GOAL) == [{}]

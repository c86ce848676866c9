"""The body model (reasoner/axioms/body.toml): one source for the planner's preconditions and
the executors' refusals (issue 22 §3)."""
import json
from pathlib import Path

import pytest

from reasoner.axioms import Domain, compile_action, plan
from reasoner.axioms.body import BodyState, body_model, load_body
from reasoner.errors import ReasoningError
from reasoner.observations import Command, Hand, Plan
from reasoner.streams import read_plan

CUT = compile_action(r"\y.\x.cut(x,y) -> divided(y)", "cut")
PUSH = compile_action(r"\y.\x.push(x,y) -> moved(y)", "push")
PUT = compile_action(r"\y.\x.put_on_top(x,y) -> on_top(x,y) & moved(x)", "put_on_top")


def test_the_shipped_model_and_its_asp():
    model = body_model()
    assert model.grasp.does == "take" and model.ungrasp.does == "let_go"
    assert model.for_action("Put_on_top").needs == ("tool_held", "patient_off_tool")   # placing keeps the object
    assert model.for_action("Push").needs == ("tool_held", "patient_off_tool", "patient_unheld", "patient_uncarried")
    assert model.for_action("push") is model.for_action("P_u_s_h")
    asp = model.asp([CUT, PUSH])
    assert ":- occurs(cut(X,Y),t), not held(X,t-1)." in asp
    assert ":- occurs(push(X,Y),t), held(Y,t-1)." in asp and "pinned(push(X,Y),Y)" in asp
    assert "held(Y,t-1)" not in asp.split("% push")[0]   # cut's patient may be held


def test_the_planner_reads_the_data(tmp_path):
    """Change the file and the planner's program changes: no second hand-written copy."""
    text = body_model_text().replace('"patient_unheld", ', '')
    path = tmp_path / "body.toml"
    path.write_text(text, encoding="utf-8")
    assert "held(Y,t-1)" not in load_body(path).asp([PUSH])


def body_model_text() -> str:
    from importlib import resources
    return resources.files("reasoner.axioms").joinpath("body.toml").read_text(encoding="utf-8")


@pytest.mark.parametrize("edit, message", [
    (('needs = ["tool_held", "patient_off_tool"]\n', 'needs = ["tool_hold"]\n'), "unknown condition 'tool_hold'"),
    (('does = "let_go"', 'does = "drop"'), "'does' must be one of"),
    (('[ungrasp]', '[ungrab]'), "[ungrab]: unknown table"),
    (('actions = ["push"', 'actions = ["cut", "push"'), None),
    (('needs = ["hand_has"]', 'needs = ["tool_held"]'), "condition 'tool_held' does not apply here"),
    (('[grasp]', '[grasp'), "not valid TOML"),
])
def test_bad_model_files_are_named_errors(tmp_path, edit, message):
    path = tmp_path / "body.toml"
    path.write_text(body_model_text().replace(*edit, 1), encoding="utf-8")
    if message is None:   # a listed action takes its group's needs
        assert "patient_unheld" in load_body(path).for_action("cut").needs
        return
    with pytest.raises(ReasoningError) as err:
        load_body(path)
    assert message in err.value.message and err.value.source == str(path)


def test_check_and_apply():
    model = body_model()
    c = [Command.parse(t) for t in ("Grasp_PoS(LeftHand, knife)", "Grasp_PrS(LeftHand, tofu)",
                                     "Put_on_top(knife, tofu)", "Ungrasp(LeftHand, knife)", "Cut(knife, tofu)")]
    s0 = BodyState()
    s1 = model.apply(s0, c[0])
    assert s1.held_by(Hand.LEFT) == "knife" and model.check(s1, c[1]) == "LeftHand already holds knife; ungrasp it first"
    assert model.check(s1, c[2]) is None and model.apply(s1, c[2]) == s1     # placing keeps it in hand
    s2 = model.apply(s1, c[3])
    assert s2 == BodyState() and model.check(s2, c[4]) == "tool knife is not in a gripper (grasp it first)"
    rest = model.apply(s0, Command.parse("Grasp_Rest(RightHand, tofu)"))
    assert model.check(rest, Command.parse("Cut(tofu, knife)")).startswith("tofu is only touched by an open hand")
    assert model.check(rest, Command.parse("Grasp_PrS(LeftHand, tofu)")).endswith("two grippers on one object")
    with pytest.raises(ReasoningError, match="command 2 Cut"):
        model.replay([c[0], Command.parse("Cut(tofu, knife)")])


def test_a_carried_patient_must_rest():
    """Push carries its patient along: a held ball is let go first (3 steps, not 2)."""
    domain = Domain(actions=(PUSH,))
    r = plan(domain, "moved(ball)", init=["holding(left_hand,ball)"], objects=["stick"])
    assert r.steps == 3 and "Ungrasp(LeftHand, ball)" in [str(c) for c in r.plan.commands[:2]]
    assert str(r.plan.commands[2]) == "Push(stick, ball)"


class RightOnly:
    """A feasibility hook whose body reaches with the right hand only for actions."""
    def __call__(self, cmd):
        return True

    def use(self, cmd, hand):
        return hand == "RightHand"


def test_feasibility_is_asked_per_hand():
    domain = Domain(actions=(CUT,))
    free = plan(domain, "divided(cucumber)", objects=["knife"])
    assert [str(c) for c in free.plan.commands] == ["Grasp_PoS(LeftHand, knife)", "Cut(knife, cucumber)"]
    right = plan(domain, "divided(cucumber)", objects=["knife"], feasible=RightOnly())
    assert [str(c) for c in right.plan.commands] == ["Grasp_PoS(RightHand, knife)", "Cut(knife, cucumber)"]


def test_plan_json_is_a_plan_file(tmp_path):
    r = plan(Domain(actions=(CUT, PUT)), "divided(cucumber) & on_top(cucumber,plate)", objects=["knife"])
    data = r.to_json()
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    p = read_plan(path)
    assert isinstance(p, Plan) and p.commands == r.plan.commands and p.goal == r.goal and p.source == "planned"
    assert data["plan"] == data["commands"] and data["steps"] == len(p.commands)


def test_plan_cli_executor_options(capsys):
    from reasoner.cli import main
    seed = str(Path(__file__).resolve().parents[2] / "corpora" / "maniac" / "seed.ccg")
    base = ["plan", "--lexicon", seed, "--objects", "knife,tomato", "--goal", "divided(tomato)", "--json"]
    assert main(base) == 0
    blind = json.loads(capsys.readouterr().out)
    assert main(base + ["--executor", "log"]) == 0          # an executor with no check can do anything
    assert json.loads(capsys.readouterr().out)["commands"] == blind["commands"]
    assert main(base + ["--scene", "kitchen.json"]) == 2    # a scene needs its executor
    assert "--scene needs --executor" in capsys.readouterr().err
    assert main(base + ["--executor", "nosuch"]) == 2
    assert "no executor plugin named 'nosuch'" in capsys.readouterr().err


# --------------------------------------------------------------------------- riders

def test_the_model_refuses_to_take_or_work_on_what_a_hand_carries():
    """Lifting an object lifts what stands on or in it (body.toml: object_uncarried,
    patient_off_tool, patient_uncarried): the executor passes what each hand carries."""
    model = body_model()
    grasp = lambda hand, obj: Command.parse(f"Grasp_PoS({hand}, {obj})")
    holding = BodyState.of({Hand.LEFT: "plate"}, carries={Hand.LEFT: ["cup"]})
    assert "cup is carried by LeftHand (it stands on or in plate)" in model.check(holding, grasp("RightHand", "cup"))
    both = model.apply(holding, grasp("RightHand", "knife"))
    assert model.check(both, Command(action="Cut", args=("knife", "cup"))) is None   # the other hand's tool
    assert "cannot work on what its tool carries" in model.check(holding, Command(action="Cut", args=("plate", "cup")))
    assert "LeftHand carries it" in model.check(both, Command(action="Push", args=("knife", "cup")))
    # a grasp takes the riders the caller names; letting go puts them down with the object
    s = model.apply(BodyState(), grasp("LeftHand", "plate"), riders=["cup", "plate"])
    assert s == holding and str(s) == "LeftHand holds plate, LeftHand carries cup"
    assert model.apply(s, Command(action="Ungrasp", args=("LeftHand", "plate"))) == BodyState()
    asp = model.asp([CUT, PUSH])
    assert ":- occurs(grasp(H,O),t), carried(O,t-1)." in asp
    assert ":- occurs(cut(X,Y),t), carried_by(Y,X,t-1)." in asp
    assert ":- occurs(push(X,Y),t), carried(Y,t-1)." in asp


@pytest.mark.parametrize("optimal", [True, False])
def test_plans_do_not_take_or_use_what_a_held_thing_lifts(kitchen, optimal):
    """The prover and the fast planner (parallel steps, P5 of planning.lp) alike."""
    # the cup stands on the plate the left hand holds: it cannot be taken before the plate is let go
    r = plan(kitchen, "on_top(cup,tray)", init=["holding(left_hand,plate)", "on_top(cup,plate)"],
             objects=["tray"], actions=["put_on_top"], optimal=optimal)
    acts = list(r.actions[0])
    assert acts.index("ungrasp(left_hand,plate)") < next(i for i, a in enumerate(acts) if a.startswith("grasp(") and "cup" in a)
    assert r.steps == 3
    # the box stands over the ball (contained(box,ball)): the ball that lifts it cannot cut it
    r = plan(kitchen, "divided(ball) & divided(box)", init=["contained(box,ball)"], objects=["knife"],
             actions=["cut"], optimal=optimal)
    assert "cut(ball,box)" not in r.actions[0] and r.steps == 2
    # a push carries its patient along: not one the other hand carries on its plate
    r = plan(kitchen, "moved(cup)", init=["holding(left_hand,plate)", "on_top(cup,plate)"],
             objects=["knife"], actions=["push"], optimal=optimal)
    acts = list(r.actions[0])
    assert acts.index("ungrasp(left_hand,plate)") < next(i for i, a in enumerate(acts) if a.startswith("push("))


@pytest.mark.parametrize("optimal", [True, False])
def test_a_stack_lifted_from_below_carries_every_layer(kitchen, optimal):
    """rides/3 follows a stack: the lid on the bowl on the tray rides the tray (else two steps:
    take the lid with the free hand, put it on the plate)."""
    r = plan(kitchen, "on_top(lid,plate)", init=["holding(left_hand,tray)", "on_top(bowl,tray)", "on_top(lid,bowl)"],
             objects=["plate"], optimal=optimal)
    assert r.actions[0][0] == "ungrasp(left_hand,tray)" and r.steps == 3


def test_a_parallel_step_is_ordered_so_that_nothing_is_taken_while_lifted(kitchen, monkeypatch):
    """The fast planner may take the cup and the plate it stands on in one step; in the canonical
    order (left hand first) the plate would lift the cup, so the replay finds the valid order."""
    from reasoner.axioms import planner
    tried = []
    replays = planner._replays
    monkeypatch.setattr(planner, "_replays", lambda *a, **k: tried.append(bool(a[5:])) or replays(*a, **k))
    goal, init = "on_top(cup,tray) & on_top(plate,bowl)", ["on_top(cup,plate)"]
    r = plan(kitchen, goal, init=init, objects=["tray", "bowl"], actions=["put_on_top"], optimal=False)
    acts = list(r.actions[0])
    assert acts[:2] == ["grasp(right_hand,cup)", "grasp(left_hand,plate)"] and tried == [False, True]
    assert r.steps == plan(kitchen, goal, init=init, objects=["tray", "bowl"], actions=["put_on_top"], optimal=True).steps

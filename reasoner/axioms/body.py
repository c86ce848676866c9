"""The robot's body as one action model, read from ``body.toml``: what each command needs of the
hands and objects and what it does to them.

The one model serves everyone who reasons about hands:

* the planner — ``asp_program(schemas)`` is the ASP of the body (the ground grasp and ungrasp
  actions, their effects and every precondition), loaded with ``body.lp``'s search constraints;
* the executors — ``BodyModel.check(state, command)`` says why a command cannot be done in a
  ``BodyState`` (None when it can), ``BodyModel.apply`` gives the state after it; the simulated
  Baxter refuses with that reason before planning any motion, and its ROS adapter opens and
  closes the grippers where the model's ``effect`` says.

The file's comment defines the vocabulary; errors name the file and the table.
"""
from __future__ import annotations

import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from pathlib import Path

from ..errors import ReasoningError
from ..fileio import read_text
from ..observations import (
    HAND_ALIASES,
    Command,
    GraspClass,
    Hand,
    grasp_class,
)

__all__ = [
    "CONDITIONS",
    "EFFECTS",
    "BodyModel",
    "BodyState",
    "CommandModel",
    "asp_program",
    "body_model",
    "fold",
    "load_body",
]

CONDITIONS = ("hand_free", "object_unheld", "object_untouched", "object_uncarried", "hand_has", "tool_held",
              "patient_off_tool", "patient_unheld", "patient_uncarried")
EFFECTS = ("take", "rest", "let_go")
_TABLES = {"grasp": ("needs", "does"), "grasp_rest": ("needs", "does"), "ungrasp": ("needs", "does"),
           "action": ("needs",)}
_HAND_CONDITIONS = {"hand_free", "object_unheld", "object_untouched", "object_uncarried", "hand_has"}
_ACTION_CONDITIONS = {"tool_held", "patient_off_tool", "patient_unheld", "patient_uncarried"}
_CARRY_CONDITIONS = {"object_uncarried", "patient_off_tool", "patient_uncarried"}


def fold(name: str) -> str:
    """An action name as the model matches it: lower case, no underscores (Take_down = TakeDown)."""
    return name.replace("_", "").lower()


@dataclass(frozen=True)
class CommandModel:
    """One kind of command: its name in the file, what it needs and (grasps, ungrasp) what it does."""
    name: str
    needs: tuple[str, ...]
    does: str | None = None


@dataclass(frozen=True)
class BodyState:
    """What each hand has: ``holds`` and ``rests`` map a hand to an object name; ``carries`` pairs
    a hand with each object it lifts along with the one it holds (what stood on or in it)."""
    holds: tuple[tuple[Hand, str], ...] = ()
    rests: tuple[tuple[Hand, str], ...] = ()
    carries: tuple[tuple[Hand, str], ...] = ()

    @classmethod
    def of(cls, holds: Mapping[Hand, str] = {}, rests: Mapping[Hand, str] = {},
           carries: Mapping[Hand, Iterable[str]] = {}) -> BodyState:
        order = lambda d: tuple(sorted(d.items(), key=lambda kv: kv[0].value))
        riders = tuple(sorted(((h, o) for h, objs in carries.items() for o in objs), key=lambda x: (x[0].value, x[1])))
        return cls(order(holds), order(rests), riders)

    def carrier(self, obj: str) -> Hand | None:
        """The hand that carries ``obj`` along with what it holds (None: none does)."""
        return next((h for h, o in self.carries if _same(o, obj)), None)

    def held_by(self, hand: Hand) -> str | None:
        return dict(self.holds).get(hand)

    def rested_on(self, hand: Hand) -> str | None:
        return dict(self.rests).get(hand)

    def holder(self, obj: str) -> Hand | None:
        return next((h for h, o in self.holds if _same(o, obj)), None)

    def rester(self, obj: str) -> Hand | None:
        return next((h for h, o in self.rests if _same(o, obj)), None)

    def __str__(self) -> str:
        parts = [f"{h.value} holds {o}" for h, o in self.holds] + [f"{h.value} rests on {o}" for h, o in self.rests]
        parts += [f"{h.value} carries {o}" for h, o in self.carries]
        return ", ".join(parts) or "both hands free"


def _same(a: str, b: str) -> bool:
    return a.lower() == b.lower()   # the planner writes knife, a scene may call it Knife


@dataclass(frozen=True)
class BodyModel:
    grasp: CommandModel
    grasp_rest: CommandModel
    ungrasp: CommandModel
    action: CommandModel
    special: tuple[tuple[str, CommandModel], ...] = ()   # folded action name -> its model
    source: str = field(default="body.toml", compare=False)

    # ------------------------------------------------------------------ which entry
    def entry(self, command: Command) -> CommandModel:
        if command.action == "Grasp":
            return self.grasp_rest if grasp_class(command.grasp) is GraspClass.REST else self.grasp
        if command.action == "Ungrasp":
            return self.ungrasp
        return self.for_action(command.action)

    def for_action(self, name: str) -> CommandModel:
        """The model of an action A(tool, patient) called ``name`` (any spelling, see ``fold``)."""
        return dict(self.special).get(fold(name), self.action)

    # ------------------------------------------------------------------ the executors' side
    def check(self, state: BodyState, command: Command) -> str | None:
        """Why ``command`` cannot be done in ``state`` (None when the body can)."""
        model = self.entry(command)
        for need in model.needs:
            reason = self._unmet(need, state, command)
            if reason:
                return reason
        return None

    def _unmet(self, need: str, state: BodyState, cmd: Command) -> str | None:
        if need in _HAND_CONDITIONS:
            hand, obj = cmd.hand, cmd.args[1]
            if need == "hand_free":
                has = state.held_by(hand)
                if has is not None:
                    return f"{hand.value} already holds {has}; ungrasp it first"
                on = state.rested_on(hand)
                return None if on is None else f"{hand.value} is resting on {on}; ungrasp it first"
            if need == "object_unheld":
                who = state.holder(obj)
                return None if who is None else f"{obj} is already held by {who.value}: two grippers on one object"
            if need == "object_untouched":
                who = state.rester(obj)
                return None if who is None else f"{obj} is under {who.value}'s open hand: two grippers on one object"
            if need == "object_uncarried":
                who = state.carrier(obj)
                return None if who is None else (f"{obj} is carried by {who.value} (it stands on or in "
                                                 f"{state.held_by(who)}): two grippers on one object")
            if need == "hand_has":
                has, on = state.held_by(hand), state.rested_on(hand)
                if (has is not None and _same(has, obj)) or (on is not None and _same(on, obj)):
                    return None
                what = f"holds {has}" if has else f"rests on {on}" if on else "holds nothing"
                return f"{hand.value} {what}, not {obj}"
        if len(cmd.args) != 2:
            return f"{cmd.action} takes (tool, patient), got {len(cmd.args)} arguments"
        tool, patient = cmd.args
        if need == "tool_held":
            if tool in HAND_ALIASES:   # a bare hand is the tool: it must be free
                hand = HAND_ALIASES[tool]
                has = state.held_by(hand)
                return None if has is None else f"{tool} holds {has}; a bare-hand action needs a free hand"
            if state.holder(tool) is not None:
                return None
            if state.rester(tool) is not None:
                return f"{tool} is only touched by an open hand (rest grasp), not held; grasp it to use it as a tool"
            return f"tool {tool} is not in a gripper (grasp it first)"
        if need == "patient_unheld":
            who = state.holder(patient)
            return None if who is None else (f"{cmd.action} carries {patient} along, but {who.value} holds it "
                                             f"(the patient must rest: ungrasp it first)")
        if need == "patient_off_tool":
            who = state.carrier(patient)
            if who is None or tool in HAND_ALIASES or not _same(state.held_by(who) or "", tool):
                return None
            return f"{patient} stands on or in {tool}, which lifts it: {cmd.action} cannot work on what its tool carries"
        if need == "patient_uncarried":
            who = state.carrier(patient)
            return None if who is None else (f"{cmd.action} carries {patient} along, but {who.value} carries it "
                                             f"(it stands on or in {state.held_by(who)}; the patient must rest)")
        raise AssertionError(need)  # load_body admits only CONDITIONS

    def effect(self, command: Command) -> str | None:
        """What ``command`` does to its hand: take, rest, let_go, or None (hands unchanged)."""
        return self.entry(command).does

    def apply(self, state: BodyState, command: Command, riders: Iterable[str] = ()) -> BodyState:
        """The state after ``command`` (which ``check`` admitted); ``riders``: what stands on or in
        the object a grasp takes (the hand carries them; the caller knows the stacks)."""
        does = self.effect(command)
        if does is None:
            return state
        holds, rests = dict(state.holds), dict(state.rests)
        carries: dict[Hand, list[str]] = {}
        for h, o in state.carries:
            carries.setdefault(h, []).append(o)
        hand, obj = command.hand, command.args[1]
        if does == "take":
            holds[hand] = obj
            carries[hand] = [r for r in riders if not _same(r, obj)]
        elif does == "rest":
            rests[hand] = obj
        else:
            holds.pop(hand, None)
            rests.pop(hand, None)
            carries.pop(hand, None)
        return BodyState.of(holds, rests, carries)

    def replay(self, commands: Iterable[Command], state: BodyState = BodyState()) -> list[BodyState]:
        """The states after each command (raises ``ReasoningError`` at the first the body cannot do)."""
        out = []
        for i, c in enumerate(commands, 1):
            reason = self.check(state, c)
            if reason:
                raise ReasoningError(f"command {i} {c}: {reason}")
            state = self.apply(state, c)
            out.append(state)
        return out

    # ------------------------------------------------------------------ the planner's side
    def asp(self, schemas: Iterable = ()) -> str:
        """The body as ASP: ground grasp/ungrasp actions, their effects and every precondition
        (the grasp/ungrasp entries and each lexicon action schema's entry). Rest grasps are not
        planned (the planner's grasps are power or precision grasps, ``grasps.grasp_for``)."""
        schemas = list(schemas)
        out = [f"% The robot's body, generated from {Path(self.source).name} by reasoner/axioms/body.py.",
               "#program base.",
               "act(grasp(H,O))   :- hand(H), object(O).",
               "act(ungrasp(H,O)) :- hand(H), object(O).",
               _effect_rule("grasp", self.grasp.does), _effect_rule("ungrasp", self.ungrasp.does),
               "#defined infeasible_use/2.",
               "% arg(A,O): O is an argument of A (the search constraints of body.lp and planning.lp read it)",
               "arg(grasp(H,O),O) :- act(grasp(H,O)).",
               "arg(ungrasp(H,O),O) :- act(ungrasp(H,O))."]
        out += [f"arg({s.atom},{p}) :- act({s.atom})." for s in schemas for p in dict.fromkeys(s.params)]
        out += ["#program plan(t).",
                "busy(H,t-1) :- hand(H), p(holding(H,O),t-1).",
                "held(O,t-1) :- hand(H), p(holding(H,O),t-1)."]
        models = [self.grasp, self.ungrasp, *(self.for_action(s.name) for s in schemas if len(s.params) == 2)]
        if any(set(m.needs) & _CARRY_CONDITIONS for m in models):
            out += ["% Riders: what stands on or in an object (on_top, contained: a container stands over what it",
                    "% holds), directly or up a stack, is lifted with it; a hand carries the riders of what it",
                    "% holds that no hand holds (carried_by(Z,O,T): Z rides on the held O). stacked(O,T): O stands",
                    "% on or in something, or something on or in it (the search constraints read it).",
                    "sits(Z,O,t-1) :- holds(on_top(Z,O),t-1), Z != O.",
                    "sits(Z,O,t-1) :- holds(contained(Z,O),t-1), Z != O.",
                    "rides(Z,O,t-1) :- sits(Z,O,t-1).",
                    "rides(Z,O,t-1) :- rides(Z,Y,t-1), sits(Y,O,t-1), Z != O.",
                    "carried_by(Z,O,t-1) :- rides(Z,O,t-1), held(O,t-1), not held(Z,t-1).",
                    "carried(Z,t-1) :- carried_by(Z,_,t-1).",
                    "stacked(O,t-1) :- sits(O,_,t-1).",
                    "stacked(O,t-1) :- sits(_,O,t-1)."]
        hand_rules = {"hand_free": ":- occurs({a}(H,O),t), busy(H,t-1).",
                      "object_unheld": ":- occurs({a}(H,O),t), held(O,t-1).",
                      "object_untouched": None,   # nothing rests in a plan: no fluent to test
                      "object_uncarried": ":- occurs({a}(H,O),t), carried(O,t-1).",
                      "hand_has": ":- occurs({a}(H,O),t), not p(holding(H,O),t-1)."}
        base = []
        for name, model in (("grasp", self.grasp), ("ungrasp", self.ungrasp)):
            out.append(f"% {name}: needs {', '.join(model.needs) or 'nothing'}")
            out += [hand_rules[n].format(a=name) for n in model.needs if hand_rules[n]]
            if "object_uncarried" in model.needs:
                base.append(f"watch({name}(H,O),O) :- act({name}(H,O)).")
        for s in schemas:
            if len(s.params) != 2:
                continue   # actions of other arities have no tool and patient: the body needs nothing
            model = self.for_action(s.name)
            head, (x, y) = str(s.atom), s.params
            out.append(f"% {s.name}: needs {', '.join(model.needs) or 'nothing'}")
            if "tool_held" in model.needs:
                out.append(f":- occurs({head},t), not held({x},t-1).")
                # the executor's reach, per hand (planner.py adds infeasible_use/2 from @feasible_use)
                out.append(f":- occurs({head},t), p(holding(H,{x}),t-1), infeasible_use({head},H).")
            if "patient_off_tool" in model.needs:
                out.append(f":- occurs({head},t), carried_by({y},{x},t-1).")
            if "patient_unheld" in model.needs:
                out.append(f":- occurs({head},t), held({y},t-1).")
                base.append(f"pinned({head},{y}) :- act({head}).")
            if "patient_uncarried" in model.needs:
                out.append(f":- occurs({head},t), carried({y},t-1).")
            if set(model.needs) & {"patient_off_tool", "patient_uncarried"}:
                base.append(f"watch({head},{y}) :- act({head}).")
        if base:
            out += ["% pinned(A,Y): A's patient Y must rest; watch(A,Z): A's preconditions read whether Z is",
                    "% carried (the search constraints of body.lp and planning.lp read them)",
                    "#program base."] + base
        return "\n".join(out) + "\n"


def _effect_rule(name: str, does: str) -> str:
    kind = {"take": "add", "let_go": "del"}[does]
    return f"schema_effect({name}(H,O),{kind},holding(H,O)) :- act({name}(H,O))."


def asp_program(schemas: Iterable = (), model: BodyModel | None = None) -> str:
    """The planner's body: the generated preconditions and effects, then ``body.lp`` (the
    redundant constraints that only prune the search)."""
    from .asp import encoding
    return (model or body_model()).asp(schemas) + "\n" + encoding("body.lp")


# ------------------------------------------------------------------------------ reading the file

def _bad(source: str, where: str, what: str) -> ReasoningError:
    return ReasoningError(f"{where}: {what}", source=source)


def _command_model(data, name: str, keys: tuple[str, ...], allowed: set[str], source: str) -> CommandModel:
    where = f"[{name}]"
    if not isinstance(data, dict):
        raise _bad(source, where, "must be a table")
    groups = {k for k, v in data.items() if isinstance(v, dict)} if name == "action" else set()
    unknown = sorted(set(data) - set(keys) - ({"actions"} if "." in name else set()) - groups)
    if unknown:
        raise _bad(source, where, f"unknown key {unknown[0]!r} (known: {', '.join(keys)})")
    needs = data.get("needs", [])
    if not isinstance(needs, list) or not all(isinstance(n, str) for n in needs):
        raise _bad(source, where, "'needs' must be a list of condition names")
    for n in needs:
        if n not in CONDITIONS:
            raise _bad(source, where, f"unknown condition {n!r} (known: {', '.join(CONDITIONS)})")
        if n not in allowed:
            raise _bad(source, where, f"condition {n!r} does not apply here (it applies to "
                                      f"{'grasps and ungrasp' if n in _HAND_CONDITIONS else 'actions'})")
    does = None
    if "does" in keys:
        does = data.get("does")
        if does not in EFFECTS:
            raise _bad(source, where, f"'does' must be one of {', '.join(EFFECTS)}, got {does!r}")
    return CommandModel(name, tuple(needs), does)


def load_body(path: str | Path | None = None) -> BodyModel:
    """The body model of a TOML file (default: the shipped ``body.toml``)."""
    if path is None:
        text = resources.files(__package__).joinpath("body.toml").read_text(encoding="utf-8")
        source = str(Path(__file__).with_name("body.toml"))
    else:
        text, source = read_text(path), str(path)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ReasoningError(f"not valid TOML: {exc}", source=source) from None
    unknown = sorted(set(data) - set(_TABLES))
    if unknown:
        raise _bad(source, f"[{unknown[0]}]", f"unknown table (known: {', '.join(_TABLES)})")
    missing = [t for t in _TABLES if t not in data]
    if missing:
        raise _bad(source, f"[{missing[0]}]", "missing table")
    models = {}
    for name, keys in _TABLES.items():
        allowed = _ACTION_CONDITIONS if name == "action" else _HAND_CONDITIONS
        models[name] = _command_model(data[name], name, keys, allowed, source)
    for name in ("grasp", "ungrasp"):
        if models[name].does not in ({"take"} if name == "grasp" else {"let_go"}):
            raise _bad(source, f"[{name}]", f"a planned {name} must do {'take' if name == 'grasp' else 'let_go'}")
    special: dict[str, CommandModel] = {}
    for group, gdata in sorted(data["action"].items()):
        if not isinstance(gdata, dict):
            continue   # 'needs' of [action] itself
        gname = f"action.{group}"
        model = _command_model(gdata, gname, ("needs",), _ACTION_CONDITIONS, source)
        names = gdata.get("actions")
        if not isinstance(names, list) or not names or not all(isinstance(n, str) and n for n in names):
            raise _bad(source, f"[{gname}]", "'actions' must be a non-empty list of action names")
        for n in names:
            key = fold(n)
            if key in special:
                raise _bad(source, f"[{gname}]", f"action {n!r} is also in [{special[key].name}]")
            special[key] = model
    return BodyModel(models["grasp"], models["grasp_rest"], models["ungrasp"], models["action"],
                     tuple(sorted(special.items())), source)


@cache
def body_model() -> BodyModel:
    """The shipped body model (read once)."""
    return load_body(None)


"""``Mind``: the one obvious entry point — observe, query, plan, execute, learn.

A Mind is a lexicon (the meanings of actions and objects), a MACFG grammar (the syntax of
action), a domain (the axiom base, with the lexicon's actions compiled to ASP) and the plugins.
Every part has a default that works out of the box:

>>> from reasoner import Mind
>>> mind = Mind()
>>> episode = mind.observe("corpora/sequences/eggplant.txt")
>>> [str(s) for s in episode.semantics if s is not None]
['cut(knife,eggplant) -> divided(eggplant)']
>>> mind.query("divided(x)").bindings
[{'x': 'eggplant'}]
"""
from __future__ import annotations

import json
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .errors import MirrorError, ValidationError
from .fileio import atomic_write, read_text
from .observations import Consequence, ExecutionReport, Plan, Triplet

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_LEXICON = ROOT / "corpora" / "maniac" / "seed.ccg"

__all__ = ["EpisodeResult", "Mind", "PlanOutcome", "QueryResult"]


@dataclass(frozen=True)
class EpisodeResult:
    """What one observed episode amounted to."""
    observations: tuple            # every observation the plugin yielded, in order
    triplets: tuple[Triplet, ...]
    forests: tuple                 # the MACFG forest after each triplet (the tree sequence)
    semantics: tuple               # each triplet's meaning (a Term), None for body actions
    world: Any = field(repr=False)  # the reasoner.axioms.World of the episode
    syntax_errors: tuple = ()      # observations the MACFG could not attach (forest kept unchanged)
    generalised: tuple = ()        # "word: provenance" for each word the lexicon had no entry for

    @property
    def final(self):
        """The final state: every fact with its provenance (observed, hidden, initial)."""
        return self.world.final

    @property
    def hidden(self):
        """Facts nobody saw, each with the axiom and the facts that derived it."""
        return self.world.final.hidden

    @property
    def consequences(self) -> tuple[Consequence, ...]:
        return tuple(o for o in self.observations if isinstance(o, Consequence))

    def to_json(self) -> dict:
        return {"triplets": [str(t) for t in self.triplets],
                "syntax_errors": [str(e) for e in self.syntax_errors],
                "generalised": list(self.generalised),
                "trees": [str(f) for f in self.forests],
                "semantics": [None if s is None else str(s) for s in self.semantics],
                **self.final.to_json()}


@dataclass(frozen=True)
class QueryResult:
    """Whether a formula holds, the bindings of its free variables, and why."""
    formula: str
    time: int
    bindings: list
    why: tuple = ()

    @property
    def holds(self) -> bool:
        return bool(self.bindings)

    def __bool__(self) -> bool:
        return self.holds


@dataclass(frozen=True)
class PlanOutcome:
    """A plan and the MACFG trees a person performing it would produce."""
    plan: Plan
    forests: tuple
    steps: int
    optimal: bool

    def __str__(self) -> str:
        return str(self.plan)


class Mind:
    """Lexicon + grammar + axioms + plugins, with defaults that work out of the box.

    ``lexicon``: a ``reasoner.ccg.Lexicon`` or a path (default ``corpora/maniac/seed.ccg``);
    ``axioms``: extra axiom files (``.lp`` or logic notation) added to the shipped base;
    ``thesis`` / ``commonsense``: switch the thesis's A1–A4 and the added common sense;
    ``generalize=False``: ignore the lexicon's ``generalize`` directive when observing (an
    action word with no entry is then an error; with it, an unseen verb borrows the meaning of
    its nearest known WordNet relative, listed in ``EpisodeResult.generalised``).
    """

    def __init__(self, lexicon=None, axioms: Sequence[str] = (), thesis: bool = True,
                 commonsense: bool = True, grammar=None, generalize: bool = True):
        from .ccg import Lexicon
        if lexicon is None or isinstance(lexicon, (str, Path)):
            lexicon = Lexicon.load(lexicon or DEFAULT_LEXICON)
        self._lexicon = lexicon
        self.axioms = tuple(str(a) for a in axioms)
        self.thesis, self.commonsense = thesis, commonsense
        self.grammar = grammar
        self.generalize = generalize
        self._domain = None
        self.episode: EpisodeResult | None = None
        self.learned = None             # the last learn()'s LearnResult

    # ------------------------------------------------------------------ parts
    @property
    def lexicon(self):
        return self._lexicon

    @lexicon.setter
    def lexicon(self, value) -> None:
        self._lexicon, self._domain = value, None

    @property
    def domain(self):
        """The axiom base with this lexicon's actions (rebuilt when the lexicon changes)."""
        if self._domain is None:
            from .axioms import Domain
            domain = Domain.from_lexicon(self._lexicon, thesis=self.thesis, commonsense=self.commonsense)
            self._domain = domain.with_axioms(*self.axioms) if self.axioms else domain
        return self._domain

    # ------------------------------------------------------------------ observing
    def observe(self, source, plugin: str = "replay", init: Iterable[str] = (), **options) -> EpisodeResult:
        """Perceive ``source`` with a perception plugin, then parse, interpret and deduce.

        ``source`` may also be an iterable of observations already made; ``init`` holds facts
        known of the scene before the first action (``on_top(cucumber,board)``); ``options`` go
        to the plugin."""
        from . import plugins
        from .axioms import World
        from .axioms.world import observations_from_triplets
        from .macfg import MACFGWarning, OnlineParser, default_action_table
        if isinstance(source, (str, Path)):
            observations = tuple(plugins.get_perception(plugin).observe(source, **options))
        else:
            observations = tuple(source)
        triplets = tuple(o for o in observations if isinstance(o, Triplet))
        # lenient: an observation the grammar cannot attach leaves the forest as it was and is
        # reported in ``syntax_errors``; meaning and deduction still use it
        parser = OnlineParser(lenient=True, **({"grammar": self.grammar} if self.grammar is not None else {}))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", MACFGWarning)  # unknown actions are constructive: expected here
            forests = tuple(parser.feed(t) for t in triplets)
        # destructive end markers (FinishedCut, ...) end a contact: they carry no meaning of their
        # own; destructive actions that undo one (Ungrasp, take_down) keep theirs
        table = default_action_table()
        meaningful = [t for t in triplets if not table.end_marker(t.action)]
        lexicon = self._lexicon if self.generalize else self._lexicon.with_generalize(None)
        index = {id(t): k for k, t in enumerate(triplets, 1)}
        named = f"{source}: " if isinstance(source, (str, Path)) else ""
        observed = observations_from_triplets(meaningful, lexicon,
                                              [f"{named}triplet {index[id(t)]}" for t in meaningful])
        by_triplet = dict(zip(map(id, meaningful), observed))
        semantics = tuple(None if id(t) not in by_triplet or by_triplet[id(t)].action.pred in ("grasp", "ungrasp")
                          else _meaning(by_triplet[id(t)]) for t in triplets)
        world = World(observed, self.domain, init=tuple(init))
        self.episode = EpisodeResult(observations, triplets, forests, semantics, world, tuple(parser.errors),
                                     _generalised(meaningful, lexicon))
        return self.episode

    def query(self, formula: str, t: int | None = None) -> QueryResult:
        """Is ``formula`` true after ``t`` actions (default: at the end), for which bindings, and why."""
        if self.episode is None:
            raise ValidationError("nothing observed yet: call observe() first")
        world = self.episode.world
        time = world.steps if t is None else t
        if isinstance(formula, str):    # a syntax error names its source, as mirror normalize's <term>
            from .logic import parse
            parse(formula, source="<query>", scope="wide")
        bindings = world.holds(formula, time)
        state = world.state(time)
        why = tuple(f for f in state.facts if _mentions(formula, f.fact, bindings))
        return QueryResult(str(formula), time, bindings, why)

    # ------------------------------------------------------------------ acting
    def plan(self, goal: str, objects: Iterable[str] = (), init: Iterable[str] | None = None,
             time_limit: float | None = 60.0, horizon: int = 30, feasible=None, executor: str | None = None,
             actions: Iterable[str] | None = None, **executor_options) -> PlanOutcome:
        """A shortest plan reaching ``goal`` from ``init`` (facts; default: nothing holds).

        The objects present are ``objects`` plus those the goal and ``init`` name; the robot's two
        hands start empty. As ``mirror plan``: a goal object that neither the lexicon knows nor
        ``objects``/``init`` declares is refused (``ReasoningError``, with did-you-mean: a typo), and an object of ``objects`` the lexicon does not know is planned
        with, with a ``ReasoningWarning``. Pass ``init=mind.episode.final.all`` to continue from an observation.
        ``executor`` (e.g. ``"baxter"``): plan only what that executor's body can do — its
        feasibility check is consulted (``executor_options`` as for ``execute``, e.g. ``scene``);
        ``feasible``: a check of your own instead. ``actions``: the lexicon's action predicates
        to plan with (``["cut", "put_on_top"]``; default all, synonyms merged), as ``mirror plan
        --actions``."""
        from .axioms import plan as asp_plan
        from .macfg import OnlineParser, triplets_from_commands
        if isinstance(objects, str) or isinstance(init, str) or isinstance(actions, str):
            # a string would be read letter by letter
            raise ValidationError("Mind.plan: objects, init and actions are lists of names/facts, not one string")
        from .axioms.diagnose import check_plan_objects
        from .axioms.domain import ReasoningWarning
        objects = tuple(objects)
        # as mirror plan and the REPL: a goal object nobody knows or declared is refused (a typo)
        for message in check_plan_objects(self._lexicon, goal, objects, tuple(init or ()),
                                          declare="objects=[...] (or a fact of init=[...])", what="objects"):
            warnings.warn(message, ReasoningWarning, stacklevel=2)
        init = tuple(f for f in (init or ()) if not f.startswith("holding("))  # the robot starts empty-handed
        if executor is not None and feasible is None:
            from .axioms.reach import executor_feasibility
            feasible = executor_feasibility(executor, goal, init, tuple(objects), **executor_options)
        elif executor_options:
            raise ValidationError(f"Mind.plan: options {', '.join(sorted(executor_options))} need executor=…")
        result = asp_plan(self.domain, goal, init=init, objects=tuple(objects), time_limit=time_limit,
                          horizon=horizon, feasible=feasible, actions=tuple(actions) if actions else None)
        plan = result.plan
        from .macfg import MACFGWarning
        parser = OnlineParser(lenient=True)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", MACFGWarning)
            forests = tuple(parser.feed(t) for t in triplets_from_commands(plan.commands))
        return PlanOutcome(plan, forests, result.steps, result.optimal)

    def execute(self, plan: Plan | PlanOutcome | str | Path, executor: str = "baxter", **options) -> ExecutionReport:
        """Run a plan on an executor plugin (``baxter`` simulates the robot by default); ``plan``
        may be a plan file (``mirror plan --json`` writes one)."""
        from . import plugins
        if isinstance(plan, PlanOutcome):
            plan = plan.plan
        elif isinstance(plan, (str, Path)):
            from .streams import read_plan
            plan = read_plan(plan)
        return plugins.get_executor(executor).execute(plan, **options)

    def instruct(self, text: str, objects: Iterable[str] = (), execute: str | None = None, **options):
        """Read an English instruction, plan its goals in order and, with ``execute`` (an executor
        name), run the plan: see ``reasoner.instruct`` (``options``: ``time_limit``, ``horizon``,
        executor options)."""
        from .instruct import instruct
        return instruct(self, text, tuple(objects) if not isinstance(objects, str) else objects,
                        execute=execute, **options)

    # ------------------------------------------------------------------ learning
    def learn(self, examples, **options):
        """Learn the lexicon from training examples (a JSONL path or parsed examples, e.g. the
        GeoQuery folds ``reasoner.spf.load_examples`` reads), starting from the current lexicon
        as the seed, with the one learner (``reasoner.ccg.learner.train``); ``options`` are
        ``LearnConfig``'s fields (``update="perceptron", online=Settings(…), hierarchy=…`` for
        the on-line learner the GeoQuery benchmark runs). The Mind then uses the learned
        lexicon; the whole result (epochs, underivable examples and, for the perceptron, its
        model with every feature weight) is kept in ``learned``."""
        from dataclasses import fields

        from .ccg.learner import LearnConfig, train
        known = {f.name for f in fields(LearnConfig)}
        unknown = sorted(set(options) - known)
        if unknown:
            raise ValidationError(f"Mind.learn: unknown option {unknown[0]!r} (known: "
                                  f"{', '.join(sorted(known))})")
        if isinstance(examples, (str, Path)):
            from .ccg.training import read_examples
            examples = read_examples(examples)
        result = train(examples, self._lexicon, LearnConfig(**options))
        self.learned = result
        self.lexicon = result.lexicon
        return self.lexicon

    # ------------------------------------------------------------------ configuration
    def save(self, path) -> Path:
        """Write the whole configuration (lexicon text included) as one JSON file, atomically."""
        config = {"mirror": 1, "lexicon": self._lexicon.to_text(), "axioms": list(self.axioms),
                  "thesis": self.thesis, "commonsense": self.commonsense}
        return atomic_write(path, json.dumps(config, indent=2) + "\n")

    @classmethod
    def load(cls, path) -> Mind:
        from .ccg import Lexicon
        text = read_text(path)
        from .streams import load_json
        config = load_json(text, str(path), error=ValidationError, what="not a mind configuration (JSON)")
        if not isinstance(config, dict) or type(config.get("mirror")) is not int or config["mirror"] != 1 \
                or "lexicon" not in config:
            raise ValidationError("not a mind configuration (needs \"mirror\": 1 and \"lexicon\")", source=str(path))
        _check_config(config, str(path))
        lexicon = Lexicon.from_text(config["lexicon"], source=f"{path}:lexicon", base=Path(path).parent)
        return cls(lexicon, axioms=config.get("axioms", ()), thesis=config.get("thesis", True),
                   commonsense=config.get("commonsense", True))


#: The keys of a saved configuration and what each must be (JSON kinds).
_CONFIG_KEYS = {"mirror": "number", "lexicon": "string", "axioms": "array of strings",
                "thesis": "boolean", "commonsense": "boolean"}


def _check_config(config: dict, source: str) -> None:
    """Each key of a mind configuration has its JSON type: no coercion (``"thesis": "no"`` is
    an error, not true), no unknown keys (a misspelt key would be silently ignored)."""
    from .observations import json_kind, json_text
    unknown = sorted(set(config) - set(_CONFIG_KEYS))
    if unknown:
        raise ValidationError(f"unknown key {unknown[0]!r} in the mind configuration "
                              f"(known: {', '.join(_CONFIG_KEYS)})", source=source)
    for key in ("lexicon", "thesis", "commonsense"):
        if key in config and json_kind(config[key]) != _CONFIG_KEYS[key]:
            raise ValidationError(f"\"{key}\" must be a JSON {_CONFIG_KEYS[key]}, not a {json_kind(config[key])} "
                                  f"({json_text(config[key])})", source=source)
    axioms = config.get("axioms", [])
    if not isinstance(axioms, list):
        raise ValidationError(f"\"axioms\" must be a JSON array of strings (file names), not a {json_kind(axioms)} "
                              f"({json_text(axioms)})", source=source)
    for i, item in enumerate(axioms):
        if not isinstance(item, str):
            raise ValidationError(f"\"axioms\"[{i}] must be a string (a file name), not a {json_kind(item)} "
                                  f"({json_text(item)})", source=source)


def _generalised(triplets, lexicon) -> tuple[str, ...]:
    """``word: provenance`` for the words of ``triplets`` that ``lexicon``'s ``generalize``
    directive gave entries (those the best parse used), in order of first use."""
    if not lexicon.generalize:
        return ()
    from .ccg import parse
    out: dict = {}
    for t in triplets:
        tokens = [t.subject, t.action, t.patient]
        if all(lexicon.entries_for(w) or lexicon.entries_for(w.lower()) for w in tokens):
            continue
        for toks in (tokens, [w.lower() for w in tokens]):
            try:
                parses = parse(lexicon, toks, k=1)
            except MirrorError:
                continue
            if parses:
                for e in parses[0].generalised:
                    out.setdefault(f"{e.word}: {e.provenance}", None)
                break
    return tuple(out)


def _meaning(observed):
    """The λ-term an observed action came from (kept in its text as ``triplet => meaning``)."""
    from .logic import parse
    text = observed.text
    return parse(text.split("=>", 1)[1].strip()) if "=>" in text else None


def _mentions(formula: str, fact: str, bindings: list) -> bool:
    """Whether ``fact`` is an instance of one of the formula's atoms under the bindings."""
    from .logic import Const, Var, literals, parse, substitute_many
    try:
        term = parse(formula)
        atoms = [a for _, a in literals(term)]
    except MirrorError:
        return False
    for b in bindings or [{}]:
        for atom in atoms:
            ground = substitute_many(atom, {Var(k): Const(v) for k, v in b.items()})
            if str(ground).replace(" ", "") == fact.replace(" ", ""):
                return True
    return False

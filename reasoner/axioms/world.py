"""Deduction: an episode's state at every time, observed facts and hidden ones with their reasons.

An episode is a sequence of observed actions, each with its direct effects (from the lexicon's
meaning). clingo grounds the time layer and the axioms step by step (``step(t)``, ``state(t)``)
in chunks of ``chunk`` steps, so memory stays flat on long episodes; each chunk starts from the
primitive state the previous one ended in. The program has one answer set (no atom depends on
itself through negation: move_ends_support reads what the step initiates, never what it ends), which
clingo computes almost entirely while grounding. Rule applications are reified (``derive``/``cause`` atoms), which
gives every hidden fact the axiom and the facts it used.
"""
from __future__ import annotations

import bisect
from dataclasses import dataclass
from typing import Iterable, Sequence

import clingo

from ..errors import InconsistencyError, ReasoningError
from .asp import check_object, hand_constant, new_control, parse_symbol
from .compiler import (
    Atom,
    check_atom,
    compile_query,
    ground_atom,
    ground_effects,
    term_text,
)
from .domain import Domain, lexicon_entries

__all__ = [
    "Fact",
    "Observed",
    "State",
    "World",
    "observation_from_semantics",
    "observations_from_semantics",
    "observations_from_triplets",
]


@dataclass(frozen=True)
class Observed:
    """One observed action: its atom and direct effects, with the text it came from."""
    action: Atom
    adds: tuple[Atom, ...] = ()
    dels: tuple[Atom, ...] = ()
    text: str = ""

    def facts(self, t: int) -> str:
        out = [f"occurs({self.action},{t})."]
        out += [f"effect({t},add,{a})." for a in self.adds]
        out += [f"effect({t},del,{d})." for d in self.dels]
        return " ".join(out)

    def __str__(self) -> str:
        return self.text or str(self.action)


@dataclass(frozen=True)
class Fact:
    """A fact with its provenance: ``observed`` (an action's effect), ``hidden`` (an axiom or a
    ramification derived it) or ``initial``; ``because`` lists the facts the axiom used.

    ``causal`` marks a hidden fact a causal axiom made true (A3, the ramifications): it is then
    primitive and persists, ``step`` is the step the axiom fired at and ``because`` the trigger
    and the facts that held before that step. A static axiom's fact holds at the state's time
    (``step``) because its premises hold there."""
    fact: str
    kind: str
    step: int | None = None
    axiom: str | None = None
    because: tuple[str, ...] = ()
    causal: bool = False

    def to_json(self) -> dict:
        return {"fact": self.fact, "because": list(self.because), "axiom": self.axiom}

    def __str__(self) -> str:
        if self.kind == "hidden":
            fired = f" at step {self.step}" if self.causal else ""
            return f"{self.fact}  [hidden: {self.axiom}{fired} from {', '.join(self.because) or 'nothing'}]"
        if self.kind == "observed":
            return f"{self.fact}  [observed at step {self.step}]"
        return f"{self.fact}  [initial]"


@dataclass(frozen=True)
class State:
    """The facts holding at one time, each with where it came from."""
    time: int
    facts: tuple[Fact, ...]

    @property
    def all(self) -> tuple[str, ...]:
        return tuple(f.fact for f in self.facts)

    @property
    def observed(self) -> tuple[str, ...]:
        return tuple(f.fact for f in self.facts if f.kind == "observed")

    @property
    def hidden(self) -> tuple[Fact, ...]:
        return tuple(f for f in self.facts if f.kind == "hidden")

    @property
    def initial(self) -> tuple[str, ...]:
        return tuple(f.fact for f in self.facts if f.kind == "initial")

    def __contains__(self, fact: str) -> bool:
        return fact in self.all

    def to_json(self) -> dict:
        return {"observed": list(self.observed), "hidden": [h.to_json() for h in self.hidden],
                "final": list(self.all)}


def _args(sym: clingo.Symbol) -> list[str]:
    return [str(a) for a in sym.arguments]


@dataclass
class _Origin:
    step: int
    kind: str           # observed | hidden | initial
    axiom: str | None = None
    because: tuple[str, ...] = ()


class World:
    """The timeline of one episode under a domain's axioms.

    ``World(observations, domain, init)`` deduces at once; ``state(t)`` / ``final`` give the
    state after ``t`` actions with provenance, ``holds(formula, t)`` answers queries with
    bindings. Contradictory observations raise ``InconsistencyError`` whose ``explanation``
    lists the clashing observations and axioms.
    """

    def __init__(self, observations: Sequence[Observed] = (), domain: Domain | None = None,
                 init: Iterable[str | Atom] = (), chunk: int = 100, pack: bool = True):
        self.domain = domain or Domain()
        self.observations: tuple[Observed, ...] = tuple(_checked(o, i) for i, o in enumerate(observations, 1))
        self.init: tuple[str, ...] = tuple(sorted({str(check_atom(a, "initial fact")) if isinstance(a, Atom)
                                                   else str(ground_atom(a)) for a in init}))
        self.chunk = max(1, int(chunk))   # most time steps one clingo grounding covers
        self.pack = pack                  # let independent parts of the world share time steps
        self._program = self.domain.axiom_program()
        self._initiations: dict[str, list[tuple[int, _Origin]]] = {}
        self._deltas: list[tuple[frozenset[str], frozenset[str]]] = []
        self._final_primitive: frozenset[str] = frozenset()
        self._cache: dict[int, State] = {}
        self._objs: dict[str, tuple[str, ...]] = {}   # fact -> its arguments (objects)
        self.ground_atoms = 0          # grounding size (atoms) summed over the chunks
        self.ground_rules = 0
        self._run()

    # ------------------------------------------------------------------ construction

    @classmethod
    def from_semantics(cls, meanings: Iterable, **kw) -> "World":
        return cls(observations_from_semantics(meanings), **kw)

    @classmethod
    def from_triplets(cls, triplets: Iterable, lexicon, **kw) -> "World":
        kw.setdefault("domain", Domain.from_lexicon(lexicon))
        return cls(observations_from_triplets(triplets, lexicon), **kw)

    @property
    def steps(self) -> int:
        return len(self.observations)

    def _run(self) -> None:
        state = set(self.init)
        for f in self.init:
            self._initiations[f] = [(0, _Origin(0, "initial"))]
            self._note(parse_symbol(f))
        index: dict[str, set[str]] = {}
        for f in state:
            for o in self._objs[f]:
                index.setdefault(o, set()).add(f)
        self._check_violations(self._solve_chunk(state, [])[2].get(0, []), 0, state)
        packable = self.pack and self._packable()
        g, n = 0, len(self.observations)
        while g < n:
            if packable:
                facts_in, schedule = self._pack(g, state, index)
            else:
                facts_in = state
                schedule = [(g + i, i + 1, None) for i in range(min(self.chunk, n - g))]
            init_t, term_t, violations, causes = self._solve_chunk(facts_in, schedule)
            per_action = self._assign(schedule, init_t, term_t, violations, causes)
            for gi, _, _ in schedule:
                t = gi + 1
                ini, ter, viol, cause = per_action.get(gi, (set(), set(), [], {}))
                removed = {f for f in ter if f in state}
                added = {f for f in ini - ter if f not in state}
                obs = self.observations[gi]
                for f in sorted(ini - ter):
                    origin = self._origin_of(f, t, obs, cause)
                    # a fact that already held keeps its reason unless an action re-asserts it
                    if f in added or origin.kind == "observed":
                        self._initiations.setdefault(f, []).append((t, origin))
                state -= removed
                state |= added
                for f in removed:
                    for o in self._objs[f]:
                        index[o].discard(f)
                for f in added:
                    for o in self._objs[f]:
                        index.setdefault(o, set()).add(f)
                self._deltas.append((frozenset(added), frozenset(removed)))
                if viol:
                    self._final_primitive = frozenset(state)
                    self._check_violations(viol, t, state, ini, ter, cause)
            g = schedule[-1][0] + 1
        self._final_primitive = frozenset(state)

    # Packing: components of the object graph (objects linked by the facts that mention them)
    # never interact under connected axioms, so independent components share one chunk's time
    # steps; each chunk grounds only the components its actions touch. Cost per action then
    # depends on the size of the touched components, not on the size of the whole state.

    def _note(self, sym: clingo.Symbol) -> str:
        f = str(sym)
        if f not in self._objs:
            self._objs[f] = tuple(str(a) for a in sym.arguments)
        return f

    def _packable(self) -> bool:
        if self.domain.asp:
            return False
        for rule in self.domain.axioms:
            atoms = [l.atom for l in rule.body if l.atom is not None and l.positive] + list(rule.heads) + list(rule.forbids)
            if any(not a.args for a in atoms) or not _connected(atoms):
                return False
        for obs in self.observations:
            if any(not a.args for a in obs.adds + obs.dels):
                return False
        return True

    def _component(self, obj: str, index, seen_objs: set[str], facts: set[str]) -> set[str]:
        objs, stack = {obj}, [obj]
        while stack:
            o = stack.pop()
            for f in index.get(o, ()):
                if f not in facts:
                    facts.add(f)
                    for o2 in self._objs[f]:
                        if o2 not in objs and o2 not in seen_objs:
                            objs.add(o2)
                            stack.append(o2)
        return objs

    def _pack(self, g: int, state, index) -> tuple[set[str], list]:
        root: dict[str, int] = {}          # object -> component id within the chunk
        members: dict[int, set[str]] = {}  # component id -> its objects
        clock: dict[int, int] = {}         # component id -> its last local step
        facts: set[str] = set()
        schedule = []
        next_id = 0
        cap = self.chunk * 50
        while g < len(self.observations) and len(schedule) < cap:
            obs = self.observations[g]
            objs = set(obs.action.args) | {x for a in obs.adds + obs.dels for x in a.args}
            comps = set()
            for o in sorted(objs):
                if o not in root:
                    cid = next_id
                    next_id += 1
                    found = self._component(o, index, set(root), facts)
                    members[cid] = found
                    clock[cid] = 0
                    for x in found:
                        root[x] = cid
                comps.add(root[o])
            t = max(clock[c] for c in comps) + 1 if comps else 1
            if t > self.chunk:
                break
            keep = min(comps)
            for c in sorted(comps - {keep}):
                members[keep] |= members.pop(c)
                clock.pop(c)
                for x in members[keep]:
                    root[x] = keep
            clock[keep] = t
            schedule.append((g, t, frozenset(members[keep])))
            g += 1
        return facts, schedule

    def _assign(self, schedule, init_t, term_t, violations, causes) -> dict:
        """Results per local step -> per action (by the objects of each fact)."""
        at: dict[int, list] = {}
        for gi, t, objs in schedule:
            at.setdefault(t, []).append((gi, objs))
        out: dict[int, tuple] = {}

        def owner(t: int, fact: str) -> int:
            acts = at[t]
            if len(acts) == 1:
                return acts[0][0]
            objs = self._objs.get(fact) or tuple(str(a) for a in parse_symbol(fact).arguments)
            for gi, members in acts:
                if members is None or any(o in members for o in objs):
                    return gi
            raise ReasoningError(f"internal: fact {fact} at step {t} belongs to no action")

        def slot(gi):
            if gi not in out:
                out[gi] = (set(), set(), [], {})
            return out[gi]

        for t, facts in init_t.items():
            for f in facts:
                slot(owner(t, f))[0].add(f)
        for t, facts in term_t.items():
            for f in facts:
                slot(owner(t, f))[1].add(f)
        for t, items in violations.items():
            if t == 0:
                continue
            for name, f in items:
                slot(owner(t, f))[2].append((name, f))
        for t, by_fact in causes.items():
            for f, reasons in by_fact.items():
                slot(owner(t, f))[3].setdefault(f, []).extend(reasons)
        return out

    def _origin_of(self, fact: str, t: int, obs: Observed, causes: dict) -> _Origin:
        if fact in {str(a) for a in obs.adds}:
            return _Origin(t, "observed")
        name, because = sorted(causes.get(fact, [("?", ())]))[0]
        return _Origin(t, "hidden", name, because)

    def _solve_chunk(self, state: set[str], schedule: Sequence[tuple]):
        ctl = new_control()
        facts = [f"init({f})." for f in sorted(state)]
        facts += [self.observations[gi].facts(t) for gi, t, _ in schedule]
        horizon = max((t for _, t, _ in schedule), default=0)
        shows = "#show initiated/2. #show terminated/2. #show cause/5. #show violation/3."
        try:
            ctl.add("base", [], "\n".join(facts) + "\n" + shows)
            ctl.add("base", [], self._program)
            parts = [("base", []), ("state", [clingo.Number(0)])]
            for t in range(1, horizon + 1):
                parts += [("step", [clingo.Number(t)]), ("state", [clingo.Number(t)])]
            ctl.ground(parts)
        except RuntimeError as exc:
            detail = "; ".join(getattr(ctl, "messages", [])) or str(exc)
            raise ReasoningError(f"clingo could not ground the episode: {detail}") from None
        self.ground_atoms += len(ctl.symbolic_atoms)
        init_t: dict[int, set[str]] = {}
        term_t: dict[int, set[str]] = {}
        violations: dict[int, list[tuple[str, str]]] = {}
        causes: dict[int, dict[str, list]] = {}

        note = self._note

        def on_model(model):
            for sym in model.symbols(shown=True):
                name, args = sym.name, sym.arguments
                if name == "initiated":
                    init_t.setdefault(args[1].number, set()).add(note(args[0]))
                elif name == "terminated":
                    term_t.setdefault(args[1].number, set()).add(note(args[0]))
                elif name == "violation":
                    violations.setdefault(args[2].number, []).append((args[0].string, str(args[1])))
                elif name == "cause":
                    causes.setdefault(args[4].number, {}).setdefault(str(args[2]), []).append(
                        (args[0].string, tuple(_args(args[3]))))

        result = ctl.solve(on_model=on_model)
        self.ground_rules += int(ctl.statistics["problem"]["lp"]["rules"])
        if not result.satisfiable:  # the deduction program has no constraints: this is a bug in user ASP
            raise InconsistencyError("the user's ASP axioms have no answer set for this episode",
                                     ["an integrity constraint in a user .lp file rejects the episode"])
        return init_t, term_t, violations, causes

    # ------------------------------------------------------------------ states

    def primitive(self, t: int) -> frozenset[str]:
        """The primitive (inertial) facts after ``t`` actions."""
        self._check_time(t)
        if t == len(self._deltas):
            return self._final_primitive
        state = set(self.init)
        for added, removed in self._deltas[:t]:
            state -= removed
            state |= added
        return frozenset(state)

    def _check_time(self, t: int) -> None:
        if not isinstance(t, int) or not 0 <= t <= len(self._deltas):
            raise ReasoningError(f"time {t} is outside the episode (0..{len(self._deltas)})")

    def _origin(self, fact: str, t: int) -> _Origin:
        hist = self._initiations.get(fact, [])
        i = bisect.bisect_right([s for s, _ in hist], t) - 1
        return hist[i][1] if i >= 0 else _Origin(0, "initial")

    def _snapshot(self, primitive: Iterable[str], extra: str = "", show: str = "") -> list[clingo.Symbol]:
        ctl = new_control()
        ctl.add("base", [], "".join(f"init({f}).\n" for f in sorted(primitive)) + extra + show)
        ctl.add("base", [], self._program)
        ctl.ground([("base", []), ("state", [clingo.Number(0)])])
        out: list[clingo.Symbol] = []
        ctl.solve(on_model=lambda m: out.extend(m.symbols(shown=True)))
        return out

    def _derivations(self, primitive: frozenset[str]) -> tuple[dict[str, tuple[str, tuple[str, ...]]], list]:
        syms = self._snapshot(primitive, show="#show derive/4. #show violation/3.")
        derives = sorted(((s.arguments[0].string, str(s.arguments[1]), tuple(_args(s.arguments[2])))
                          for s in syms if s.name == "derive"), key=lambda d: (d[1], d[0], d[2]))
        violations = sorted((s.arguments[0].string, str(s.arguments[1])) for s in syms if s.name == "violation")
        # A well-founded (shortest) derivation per derived fact: rounds of a fixpoint.
        known = set(primitive)
        chosen: dict[str, tuple[str, tuple[str, ...]]] = {}
        pending = [d for d in derives if d[1] not in known]
        while pending:
            ready = [d for d in pending if all(b in known for b in d[2])]
            if not ready:
                break
            for name, fact, body in ready:
                if fact not in chosen:
                    chosen[fact] = (name, body)
            known.update(chosen)
            pending = [d for d in pending if d[1] not in known]
        return chosen, violations

    def state(self, t: int | None = None) -> State:
        """The state after ``t`` actions (default: the end), with the provenance of every fact."""
        t = len(self._deltas) if t is None else t
        self._check_time(t)
        if t not in self._cache:
            primitive = self.primitive(t)
            derived, _ = self._derivations(primitive)
            facts = []
            for f in primitive:
                o = self._origin(f, t)
                facts.append(Fact(f, o.kind, o.step, o.axiom, o.because, causal=o.kind == "hidden"))
            for f, (name, body) in derived.items():
                facts.append(Fact(f, "hidden", t, name, body))
            self._cache[t] = State(t, tuple(sorted(facts, key=lambda x: x.fact)))
        return self._cache[t]

    @property
    def final(self) -> State:
        return self.state()

    def _atoms(self) -> list[Atom]:
        """The atoms of the initial state and of every observation's effects (the state's
        vocabulary: an action atom is no fact of a state)."""
        out = [ground_atom(f) for f in self.init]
        for o in self.observations:
            out += [*o.adds, *o.dels]
        return out

    def holds(self, formula, t: int | None = None) -> list[dict[str, str]]:
        """Bindings of the formula's free variables that make it true after ``t`` actions.

        A ground formula gives ``[{}]`` when it holds and ``[]`` when it does not. A predicate
        that neither the domain nor the episode mentions, or one with another number of
        arguments, is refused (``diagnose.check_query``): it could only answer no.
        """
        t = len(self._deltas) if t is None else t
        from .diagnose import check_query
        check_query(self.domain, term_text(formula), self._atoms())
        rules, names = compile_query(term_text(formula), time="0")
        state = self.state(t)
        ctl = new_control()
        ctl.add("base", [], "".join(f"holds({f},0).\n" for f in state.all) + rules + "#show answer/%d." % len(names))
        ctl.ground([("base", [])])
        answers: list[dict[str, str]] = []
        ctl.solve(on_model=lambda m: answers.extend(
            dict(zip(names, _args(s))) for s in m.symbols(shown=True)))
        return sorted(answers, key=lambda d: [d[n] for n in names])

    # ------------------------------------------------------------------ inconsistency

    def _trace(self, fact: str, t: int, primitive: frozenset[str], derived: dict, seen: set) -> list[str]:
        """Lines explaining why ``fact`` holds at ``t``, down to observations."""
        if fact in seen:
            return []
        seen.add(fact)
        if fact in derived:
            name, body = derived[fact]
            lines = [f"{fact} follows by {name} from {', '.join(body) or 'nothing'}"]
            for b in body:
                lines += self._trace(b, t, primitive, derived, seen)
            return lines
        o = self._origin(fact, t)
        if o.kind == "observed":
            return [f"{fact} is an effect of step {o.step}: {self.observations[o.step - 1]}"]
        if o.kind == "hidden":
            lines = [f"{fact} follows at step {o.step} by {o.axiom} from {', '.join(o.because)}"]
            for b in o.because:
                lines += self._trace(b, max(o.step - 1, 0), self.primitive(max(o.step - 1, 0)), derived, seen)
            return lines
        return [f"{fact} holds initially"]

    def _check_violations(self, violations, t, state, ini=(), ter=(), causes=None) -> None:
        if not violations:
            return
        name, fact = sorted(violations)[0]
        where = f"after step {t} ({self.observations[t - 1]})" if t else "in the initial state"
        lines = [f"{name}: {fact} {where}"]
        if name == "conflicting effects":
            obs = self.observations[t - 1]
            for kind, group in (("makes", ini), ("ends", ter)):
                if fact in {str(a) for a in (obs.adds if kind == "makes" else obs.dels)}:
                    lines.append(f"step {t} ({obs}) {kind} {fact} directly")
                for cname, because in sorted((causes or {}).get(fact, [])):
                    lines.append(f"{cname} {kind} {fact} because of {', '.join(because)}")
        else:
            primitive = frozenset(state)
            derived, _ = self._derivations(primitive)
            seen: set[str] = set()
            for f in self._involved(name, fact, primitive, derived):
                lines += self._trace(f, t, primitive, derived, seen)
            if name == "effect contradicted by the axioms":
                lines.append(f"step {t} ({self.observations[t - 1]}) says {fact} no longer holds")
        raise InconsistencyError(f"inconsistent observations: {'; '.join(lines)}", lines)

    def _involved(self, name: str, fact: str, primitive, derived) -> list[str]:
        """The facts a violation rests on: for a cycle, its edges; otherwise the fact itself."""
        if "acyclic" not in name:
            return [fact]
        import networkx as nx
        pred = fact.split("(", 1)[0]
        g = nx.DiGraph()
        for f in sorted(set(primitive) | set(derived)):
            s = parse_symbol(f)
            if s.name == pred and len(s.arguments) == 2:
                g.add_edge(str(s.arguments[0]), str(s.arguments[1]))
        start = str(parse_symbol(fact).arguments[0])
        try:
            cycle = nx.find_cycle(g, start)
        except nx.NetworkXNoCycle:
            return [fact]
        return [f"{pred}({a},{b})" for a, b in cycle]


def _checked(obs: Observed, index: int) -> Observed:
    """An observation whose atoms are all ASP names (the boundary: ``Observed`` values built by
    callers, not only by the readers below, reach clingo)."""
    if not isinstance(obs, Observed):
        raise ReasoningError(f"observation {index} is a {type(obs).__name__}, not an Observed action")
    where = f"observation {index}"
    check_atom(obs.action, f"the action of {where}")
    for a in obs.adds + obs.dels:
        check_atom(a, f"an effect of {where}")
    return obs


def _connected(atoms) -> bool:
    """True when the atoms are linked through shared variables or constants."""
    if len(atoms) <= 1:
        return True
    groups = [set(a.args) for a in atoms]
    linked = groups[0]
    rest = groups[1:]
    changed = True
    while rest and changed:
        changed = False
        for g in list(rest):
            if g & linked:
                linked |= g
                rest.remove(g)
                changed = True
    return not rest


# --------------------------------------------------------------------------- reading episodes

def observation_from_semantics(meaning, text: str | None = None) -> Observed:
    """One observed action from its ground meaning ``cut(knife,cucumber) -> divided(cucumber)``."""
    term = term_text(meaning)
    action, adds, dels = ground_effects(term)
    return Observed(action, adds, dels, text or str(term))


def observations_from_semantics(meanings: Iterable) -> list[Observed]:
    return [observation_from_semantics(m) for m in meanings]


_BODY_ACTIONS = {"grasp": "grasp", "ungrasp": "ungrasp", "release": "ungrasp"}


def _entity_constant(word: str, lexicon) -> str:
    """The constant a lexicon gives a word (``Knife := N : knife``), else the word lower-cased."""
    hand = hand_constant(word)
    if hand:
        return hand
    from ..logic.terms import Const
    if lexicon is not None and hasattr(lexicon, "entries_for"):
        entries = lexicon.entries_for(word)
    else:
        entries = [e for e in (lexicon_entries(lexicon) if lexicon is not None else [])
                   if e.word.casefold() == word.casefold()]
    for entry in entries:
        if isinstance(entry.semantics, Const):
            return entry.semantics.name
    return word[:1].lower() + word[1:]


def observations_from_triplets(triplets: Iterable, lexicon, places: Sequence[str] | None = None) -> list[Observed]:
    """Observed actions from triplets: Grasp/Ungrasp as the body's actions, the rest parsed by the
    CCG lexicon into their meanings (the best parse). An action the lexicon has no entry for (a
    generator made its meaning: ``Cutt``) has no known effects: a ``ReasoningWarning`` names it,
    where it is (``places[i]``, e.g. ``FILE:LINE``, else its observation number) and the nearest
    written words."""
    out = []
    for i, trip in enumerate(triplets, 1):
        subject, action, patient = trip.subject, trip.action, trip.patient
        base = action.split("_", 1)[0].lower() if action.lower().startswith("grasp_") else action.lower()
        if base in _BODY_ACTIONS and hand_constant(subject):
            hand, obj = hand_constant(subject), _entity_constant(patient, lexicon)
            check_object(obj, f"(the patient {patient!r} of observation {i}: {trip})")
            atom = Atom(_BODY_ACTIONS[base], (hand, obj))
            held = Atom("holding", (hand, obj))
            out.append(Observed(atom, (held,), (), str(trip)) if _BODY_ACTIONS[base] == "grasp"
                       else Observed(atom, (), (held,), str(trip)))
            continue
        meaning, derivation = _parse_triplet(trip, lexicon, i)
        where = places[i - 1] if places is not None and i <= len(places) else f"observation {i}"
        _warn_generated_action(trip, derivation, lexicon, where)
        try:
            out.append(observation_from_semantics(meaning, f"{trip} => {meaning}"))
        except ReasoningError as exc:
            raise ReasoningError(f"observation {i} ({trip}): {exc.message}") from None
    return out


def _warn_generated_action(trip, derivation, lexicon, where: str) -> None:
    """The warning for an action word whose entry a generator made (the lexicon has none)."""
    import difflib
    import warnings

    from ..ccg.category import is_action_category
    from ..macfg.actions import default_action_table
    from .domain import ReasoningWarning
    if default_action_table().end_marker(trip.action):
        return          # FinishedCut ends a contact: it has no meaning of its own to miss
    for leaf in derivation.leaves():
        if leaf.word != trip.action or getattr(leaf.entry, "generator", None) is None:
            continue
        actions = {e.word.lower(): e.word for e in lexicon_entries(lexicon)
                   if e.generator is None and is_action_category(e.category)}
        near = [actions[w] for w in difflib.get_close_matches(trip.action.lower(), sorted(actions), n=1)]
        if near and trip.action[:1].isupper():
            near = [near[0][:1].upper() + near[0][1:]]     # as the stream writes actions: Cut
        hint = f" (did you mean {near[0]}?)" if near else ""
        warnings.warn(f"{where}: action {trip.action!r} has no meaning in the lexicon{hint}: generator "
                      f"/{leaf.entry.generator}/ supplied {leaf.semantics}, so its effects are unknown",
                      ReasoningWarning, stacklevel=3)


def _parse_triplet(trip, lexicon, index: int):
    """The best parse's meaning of a triplet, and its derivation."""
    from ..ccg import parse as ccg_parse
    from ..errors import MirrorError
    tokens = [trip.subject, trip.action, trip.patient]
    last: Exception | None = None
    for toks in (tokens, [t.lower() for t in tokens]):
        try:
            parses = ccg_parse(lexicon, toks, k=1)
        except MirrorError as exc:
            last = exc
            continue
        if parses:
            return parses[0].semantics, parses[0].derivation
    msg = last.message if isinstance(last, MirrorError) else "no parse"
    raise ReasoningError(f"observation {index} ({trip}): the lexicon gives no meaning: {msg}")

"""Kinds of objects (affordances): what an object is decides which actions it can take part in.

A lexicon declares them, one statement a line (``lexicon.lark``)::

    kind tool                          a kind, under the root kind ``thing``
    kind edge_tool stirrer < tool      kinds under another kind (one parent each: a tree)
    kind spoon fork : stirrer          objects and their kinds (one or more)
    argkinds cut chop : edge_tool food the kind of each argument of actions (``thing``: any)

An object the lexicon does not list takes its kinds from WordNet: the declared kinds whose name is
a lemma of one of its senses or of their hypernyms (knife.n.01 < edge_tool.n.01: a knife is an
edge tool). The senses asked are those of the object's first sense in ``noun.artifact`` or
``noun.food`` (a kitchen's objects are artifacts and food), all senses of that lexicographer file
(a mug is mug.n.04, the drinking vessel, not the mug of beer or the face); with none there, the
first noun sense. A listed object has exactly its declared kinds (and their ancestors): the list
corrects WordNet (a spoon is a container in WordNet, a stirrer here). An object neither listed nor
known to WordNet (``object_014``, or any object when WordNet is not installed) has unknown kinds
and may fill any argument: the robot knows nothing against it.

Argument kinds are declared or learned from observations (:func:`learn_argkinds`): the least
common WordNet hypernym of the objects seen in an argument (knives and cleavers: edge_tool).
The kind hierarchy reuses GeoQuery's :class:`~reasoner.spf.types.TypeHierarchy` (a tree of names
with ``ancestors``/``is_subtype``); ``Kinds.subtypes()`` is the ``subtypes`` argument of
:func:`reasoner.logic.infer_types`, so kinds can be read as subtypes of entities (``e``).
"""
from __future__ import annotations

import difflib
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from functools import cached_property, lru_cache

from .errors import LexiconError
from .spf.types import TypeHierarchy

__all__ = [
    "THING",
    "KindError",
    "KindStatement",
    "Kinds",
    "kind_phrase",
    "kind_text",
    "learn_argkinds",
    "object_senses",
    "observed_actions",
    "wordnet_names",
]

THING = "thing"
_KITCHEN_FILES = ("noun.artifact", "noun.food")


class KindError(LexiconError):
    """A bad kind declaration: an unknown kind, a cycle, an argument kind no object has."""


@dataclass(frozen=True)
class KindStatement:
    """One ``kind`` or ``argkinds`` statement as written: ``names relation targets``.

    ``relation`` is ``""`` (root kinds), ``"<"`` (kinds under a kind) or ``":"`` (objects of kinds;
    for ``argkinds``, actions and one kind per argument)."""
    keyword: str
    names: tuple[str, ...]
    relation: str = ""
    targets: tuple[str, ...] = ()
    source: str | None = field(default=None, compare=False)
    line: int | None = field(default=None, compare=False)

    def __str__(self) -> str:
        out = f"{self.keyword} {' '.join(self.names)}"
        return out + (f" {self.relation} {' '.join(self.targets)}" if self.relation else "")

    @property
    def where(self) -> str:
        return f"{self.source or '<text>'}:{self.line}" if self.line else (self.source or "<text>")

    def error(self, message: str) -> KindError:
        return KindError(message, source=self.source, line=self.line)


def kind_text(kind: str) -> str:
    """A kind as words: ``edge_tool`` -> ``edge tool``."""
    return kind.replace("_", " ")


def kind_phrase(kind: str) -> str:
    """A kind with its article: ``an edge tool``, ``a container``."""
    text = kind_text(kind)
    return ("an " if text[:1] in "aeiou" else "a ") + text


def _hint(name: str, known: Iterable[str]) -> str:
    near = difflib.get_close_matches(name, sorted(known), n=3, cutoff=0.6)
    return f"; did you mean {' or '.join(near)}?" if near else ""


# ============================================================================ WordNet defaults

def object_senses(word: str):
    """The WordNet senses an object name is read in (see the module docstring): a tuple of
    synsets, ``()`` for a word WordNet does not know, ``None`` when WordNet is not installed."""
    from .wordnet import NOUN, WordNetError, open_wordnet
    try:
        wn = open_wordnet()
        senses = wn.synsets(word, NOUN)
    except WordNetError:
        return None
    kitchen = next((s.lexname for s in senses if s.lexname in _KITCHEN_FILES), None)
    if kitchen is None:
        return senses[:1]
    return tuple(s for s in senses if s.lexname == kitchen)


@lru_cache(maxsize=8192)
def wordnet_names(word: str) -> frozenset[str] | None:
    """Lemma names (lower case) of an object's senses and all their hypernyms; None when WordNet
    is not installed, empty for an unknown word."""
    senses = object_senses(word)
    if senses is None:
        return None
    from .wordnet import HYPERNYM, INSTANCE_HYPERNYM, open_wordnet
    wn = open_wordnet()
    names: set[str] = set()
    for s in senses:
        for h in (s,) + wn.closure(s, (HYPERNYM, INSTANCE_HYPERNYM)):
            names.update(lemma.lower() for lemma in h.lemmas)
    return frozenset(names)


# ============================================================================ the knowledge

@dataclass(frozen=True)
class Kinds:
    """A kind tree, the declared kinds of objects and the argument kinds of actions.

    ``hierarchy`` holds (kind, parent) pairs (root kinds under ``thing``); ``objects`` (object,
    kinds) and ``argkinds`` (action, one kind per argument) are sorted; ``wordnet`` says whether
    undeclared objects take their kinds from WordNet. ``origins`` maps an action or object to the
    place it was declared (for messages)."""
    hierarchy: TypeHierarchy = field(default_factory=TypeHierarchy)
    objects: tuple[tuple[str, tuple[str, ...]], ...] = ()
    argkinds: tuple[tuple[str, tuple[str, ...]], ...] = ()
    wordnet: bool = True
    origins: tuple[tuple[str, str], ...] = field(default=(), compare=False)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_statements(cls, statements: Iterable[KindStatement], *, wordnet: bool = True) -> Kinds:
        """Check and collect declarations (in any order). Errors name the statement's file:line:
        an unknown kind, a kind with two parents, a cycle, a name both kind and object, an
        action given argument kinds twice."""
        from .axioms.asp import is_identifier
        statements = list(statements)
        parent: dict[str, str] = {}
        declared_at: dict[str, KindStatement] = {}
        for st in statements:
            if st.keyword != "kind" or st.relation == ":":
                continue
            for name in st.names + st.targets:
                if not is_identifier(name):
                    raise st.error(f"kind name {name!r} is not a constant (lower-case letter first)")
            if len(st.targets) > 1:
                raise st.error(f"a kind has one parent (a tree), not {len(st.targets)}: {', '.join(st.targets)}")
            for name in st.names:
                if name == THING:
                    raise st.error(f"{THING!r} is the root kind; it has no parent")
                if st.relation != "<":  # a root kind, unless placed elsewhere
                    parent.setdefault(name, THING)
                    declared_at.setdefault(name, st)
                    continue
                old = parent.get(name)
                if old not in (None, THING) and old != st.targets[0]:
                    raise st.error(f"kind {name!r} has one parent: {old} (at {declared_at[name].where}) "
                                   f"and {st.targets[0]}")
                parent[name], declared_at[name] = st.targets[0], st
        known = set(parent) | {THING}
        for name, st in declared_at.items():
            if parent[name] not in known:
                raise st.error(f"unknown kind {parent[name]!r} (declare it with 'kind {parent[name]}')"
                               + _hint(parent[name], known))
        for name in sorted(parent):  # cycles: walk up from every kind
            path = [name]
            while parent.get(path[-1], THING) != THING:
                path.append(parent[path[-1]])
                if path[-1] in path[:-1]:
                    cycle = path[path.index(path[-1]):]
                    raise declared_at[cycle[-2]].error("cyclic kind hierarchy: " + " < ".join(cycle))
        objects: dict[str, set[str]] = {}
        argkinds: dict[str, tuple[str, ...]] = {}
        origins: dict[str, str] = {}
        typed = {obj: st for st in statements if st.keyword == "kind" and st.relation == ":" for obj in st.names}
        for st in statements:
            if st.keyword == "kind" and st.relation == ":":
                for kind in st.targets:
                    if kind in typed and kind not in known:
                        raise st.error(f"{kind!r} is an object (at {typed[kind].where}: 'kind {kind} : …'), "
                                       f"not a kind; a sub-kind is declared with 'kind {kind} < PARENT'")
                    if kind not in known:
                        raise st.error(f"unknown kind {kind!r} (declare it with 'kind {kind}')" + _hint(kind, known))
                for obj in st.names:
                    if not is_identifier(obj):
                        raise st.error(f"object {obj!r} is not a constant (lower-case letter first)")
                    if obj in known:
                        raise st.error(f"{obj!r} is declared a kind (at {declared_at[obj].where if obj in declared_at else 'the root'}) "
                                       "and an object")
                    objects.setdefault(obj, set()).update(st.targets)
                    origins.setdefault(obj, st.where)
            elif st.keyword == "argkinds":
                for kind in st.targets:
                    if kind not in known:
                        raise st.error(f"unknown kind {kind!r} in argkinds (declare it with 'kind {kind}')"
                                       + _hint(kind, known))
                for action in st.names:
                    if action in argkinds and argkinds[action] != st.targets:
                        raise st.error(f"argument kinds of {action!r} declared twice (first at {origins[action]})")
                    argkinds[action] = st.targets
                    origins.setdefault(action, st.where)
        return cls(TypeHierarchy(tuple(sorted(parent.items()))),
                   tuple(sorted((o, tuple(sorted(k))) for o, k in objects.items())),
                   tuple(sorted(argkinds.items())), wordnet, tuple(sorted(origins.items())))

    def with_argkinds(self, action: str, kinds: Iterable[str], origin: str = "learned") -> Kinds:
        """These kinds plus (or with new) argument kinds for ``action``."""
        kinds = tuple(kinds)
        for k in kinds:
            if not self.is_kind(k):
                raise KindError(f"unknown kind {k!r} for {action!r}" + _hint(k, self.kinds))
        table = dict(self.argkinds) | {action: kinds}
        origins = dict(self.origins) | {action: origin}
        return replace(self, argkinds=tuple(sorted(table.items())), origins=tuple(sorted(origins.items())))

    def with_kind(self, kind: str, parent: str = THING, children: Iterable[str] = ()) -> Kinds:
        """These kinds plus a new kind under ``parent`` with the given kinds moved under it."""
        table = dict(self.hierarchy.parents) | {kind: parent} | {c: kind for c in children}
        return replace(self, hierarchy=TypeHierarchy(tuple(sorted(table.items()))))

    # ------------------------------------------------------------------ queries
    @cached_property
    def _parent(self) -> dict[str, str]:
        return dict(self.hierarchy.parents)

    @cached_property
    def _objects(self) -> dict[str, tuple[str, ...]]:
        return dict(self.objects)

    @cached_property
    def _argkinds(self) -> dict[str, tuple[str, ...]]:
        return dict(self.argkinds)

    @cached_property
    def _origins(self) -> dict[str, str]:
        return dict(self.origins)

    @property
    def kinds(self) -> tuple[str, ...]:
        """Every kind, ``thing`` included, sorted."""
        return tuple(sorted(set(self._parent) | {THING}))

    def is_kind(self, name: str) -> bool:
        return name == THING or name in self._parent

    def origin(self, name: str) -> str | None:
        """Where an object's kinds or an action's argument kinds were declared (or ``learned``)."""
        return self._origins.get(name)

    def ancestors(self, kind: str) -> tuple[str, ...]:
        """``kind`` and the kinds above it, nearest first, ending with ``thing``."""
        if not self.is_kind(kind):
            raise KindError(f"unknown kind {kind!r}" + _hint(kind, self.kinds))
        up = self.hierarchy.ancestors(kind)
        return up if up[-1] == THING else up + (THING,)

    def subtypes(self) -> dict[str, str]:
        """The kind tree as λ-calculus subtypes of entities (kind -> parent, ``thing`` -> ``e``):
        the ``subtypes`` argument of :func:`reasoner.logic.infer_types`."""
        return self.hierarchy.as_dict() | {THING: "e"}

    def signature(self, objects: Iterable[str] = ()) -> dict:
        """λ-calculus types from the kinds: each action with argument kinds ``<k1,<k2,t>>``, each
        object with one most specific kind that kind (objects of several kinds, or unknown ones,
        are left out: the types have no intersections). With ``subtypes()``, ``infer_types``
        then refuses ``cut(bowl,tomato)``."""
        from .logic.types import BasicType, FunctionType
        out: dict = {}
        for action, needs in self.argkinds:
            ty = BasicType("t")
            for k in reversed(needs):
                ty = FunctionType(BasicType(k), ty)
            out[action] = ty
        for o in objects:
            kinds = self.kinds_of(o)
            low = [] if kinds is None else [k for k in kinds if not any(x != k and self.is_subkind(x, k) for x in kinds)]
            if len(low) == 1:
                out[o] = BasicType(low[0])
        return out

    def is_subkind(self, kind: str, other: str) -> bool:
        return other in self.ancestors(kind)

    def declared(self, obj: str) -> bool:
        return obj in self._objects

    @cached_property
    def _object_kinds(self) -> dict[str, frozenset[str] | None]:
        return {}

    def kinds_of(self, obj: str) -> frozenset[str] | None:
        """Every kind of an object (declared, else by WordNet), closed upward; None: unknown."""
        cache = self._object_kinds
        if not self._parent:
            return None   # no kinds declared: nothing is known about any object
        if obj not in cache:
            base = self._objects.get(obj)
            if base is None:
                names = wordnet_names(obj) if self.wordnet else None
                base = None if not names else tuple(k for k in self._parent if k in names)
            cache[obj] = None if base is None else frozenset(a for k in base for a in self.ancestors(k)) | {THING}
        return cache[obj]

    def is_a(self, obj: str, kind: str) -> bool:
        """True when ``obj`` is of ``kind`` (or its kinds are unknown, or ``kind`` is ``thing``)."""
        if kind == THING:
            return True
        kinds = self.kinds_of(obj)
        return kinds is None or kind in kinds

    def needs(self, action: str) -> tuple[str, ...] | None:
        """The declared or learned kind of each argument of ``action`` (None: unconstrained)."""
        return self._argkinds.get(action)

    def well_kinded(self, action: str, args: Iterable[str]) -> bool:
        """True when every argument of ``action(args)`` is of the kind the action needs there."""
        needs = self.needs(action)
        return needs is None or all(self.is_a(o, k) for o, k in zip(args, needs))

    def describe(self, obj: str) -> str:
        """An object's most specific kinds, as words (``edge tool``), or ``unknown``."""
        kinds = self.kinds_of(obj)
        if kinds is None:
            return "of unknown kind"
        low = sorted(k for k in kinds if k != THING and not any(o != k and self.is_subkind(o, k) for o in kinds))
        return " and ".join(kind_phrase(k) for k in low) if low else "of no declared kind"

    def common_kind(self, kinds: Iterable[frozenset[str] | None]) -> str:
        """The most specific kind every one of these kind sets has (``thing`` when none or when
        a set is unknown); ties go to the alphabetically first."""
        sets = list(kinds)
        if not sets or any(s is None for s in sets):
            return THING
        common = frozenset.intersection(*sets)
        return max(sorted(common), key=lambda k: len(self.ancestors(k)))


# ============================================================================ learning

def observed_actions(pairs: Iterable) -> list[tuple[str, tuple[str, ...]]]:
    """The ground actions of training pairs (``{"semantics": "chopping(cleaver,carrot) -> ..."}``
    or objects with a ``semantics`` attribute): the action atom of each meaning, as
    (predicate, constants). Pairs whose meaning is not an action over constants are skipped."""
    from .logic import parse, uncurry
    from .logic.terms import Const, Imp
    out = []
    for pair in pairs:
        text = pair.get("semantics") if isinstance(pair, dict) else getattr(pair, "semantics", pair)
        term = parse(text, scope="wide") if isinstance(text, str) else text
        if isinstance(term, Imp):
            term = term.left
        head, args = uncurry(term)
        if isinstance(head, Const) and args and all(isinstance(a, Const) for a in args):
            out.append((head.name, tuple(a.name for a in args)))
    return out


def _proper_hypernyms(word: str):
    """Every proper hypernym of the senses an object is read in (None: unknown or no WordNet)."""
    senses = object_senses(word)
    if not senses:
        return None
    from .wordnet import HYPERNYM, INSTANCE_HYPERNYM, open_wordnet
    wn = open_wordnet()
    return {h for s in senses for h in wn.closure(s, (HYPERNYM, INSTANCE_HYPERNYM))}


def _least_common_hypernym(words: Iterable[str]):
    """The deepest synset that is a proper hypernym of a sense of every word (knife, cleaver:
    edge_tool.n.01, since a cleaver is a knife); None when a word is unknown or none is common."""
    from .wordnet import open_wordnet
    sets = [_proper_hypernyms(w) for w in sorted(set(words))]
    if not sets or any(s is None for s in sets):
        return None
    common = set.intersection(*sets)
    if not common:
        return None
    wn = open_wordnet()
    depth = {s: max(len(p) for p in wn.hypernym_paths(s)) for s in common}
    return max(sorted(common), key=lambda s: depth[s])


def learn_argkinds(observations: Iterable[tuple[str, tuple[str, ...]]], kinds: Kinds | None = None,
                   *, overwrite: bool = False) -> Kinds:
    """Argument kinds learned from what was observed: for each action and argument, the least
    common WordNet hypernym of the objects seen there.

    The hypernym becomes a kind: the declared kind of that name, or a new kind (named after the
    synset's first lemma) placed in the tree under the nearest declared kind above it, with the
    declared kinds below it moved under it. When an observed object is not of the learned kind
    (its declared kinds say otherwise), or WordNet does not know it, the argument gets the most
    specific kind all observed objects share (often ``thing``: no constraint). Actions with
    declared argument kinds keep them unless ``overwrite``."""
    from .wordnet import HYPERNYM, INSTANCE_HYPERNYM, WordNetError, open_wordnet
    kinds = Kinds() if kinds is None else kinds
    seen: dict[str, list[tuple[str, ...]]] = {}
    for action, args in observations:
        seen.setdefault(action, []).append(tuple(args))
    for action in sorted(seen):
        if kinds.needs(action) is not None and not overwrite:
            continue
        arities = {len(a) for a in seen[action]}
        if len(arities) != 1:
            raise KindError(f"action {action!r} observed with {sorted(arities)} arguments")
        learned = []
        for i in range(arities.pop()):
            objs = sorted({a[i] for a in seen[action]})
            try:
                synset = _least_common_hypernym(objs)
            except WordNetError:
                synset = None
            kind = THING
            if synset is not None:
                name = synset.lemmas[0].lower()
                if not kinds.is_kind(name):
                    wn = open_wordnet()
                    above = {lemma.lower() for h in wn.closure(synset, (HYPERNYM, INSTANCE_HYPERNYM)) for lemma in h.lemmas}
                    parents = [k for k in kinds.kinds if k in above]
                    parent = max(parents, key=lambda k: len(kinds.ancestors(k))) if parents else THING
                    below = [k for k in kinds.kinds if k != THING and kinds.ancestors(k)[1] == parent
                             and synset.lemmas[0].lower() in (wordnet_names(k) or ())]
                    kinds = kinds.with_kind(name, parent, below)
                kind = name
            if kind == THING or not all(kinds.kinds_of(o) is not None and kinds.is_a(o, kind) for o in objs):
                kind = kinds.common_kind(kinds.kinds_of(o) for o in objs)
            learned.append(kind)
        kinds = kinds.with_argkinds(action, learned, origin="learned from observations")
    return kinds

"""Lexical induction (GENLEX) by inverse-λ (SPEC §4, "Learning").

For one example (tokens, meaning H) the tokens without an entry get a placeholder meaning, an
unknown ``U0``, ``U1`` … for each category the seed allows unknown tokens (its template-less
generators, e.g. ``generator /[a-z_]+/ := (AP\\NP)/NP``). The chart then gives derivations whose
meanings contain those unknowns; each derivation is solved top-down: the root must mean H;
at a forward or backward application whose argument is known, the function is found by
``inverse_left``; when the function is known, the argument by ``inverse_right``; when neither
is known (two unknown tokens), the meaning is *split*: each closed term in an argument position of
H (outermost first, at most :data:`MAX_SPLITS`) is tried as the argument. Unary rules without semantics pass the
meaning through. Derivations using composition or type raising are not inverted (their
application-only twins are). Every solution is checked by substituting it into the root's
meaning and β-normalising: it must give H up to α.

Bounds: at most ``max_unknown`` (2) unknown tokens, :data:`MAX_DERIVATIONS` derivations per
root, :data:`MAX_SPLITS` splits per node, ``inverse.MAX_CANDIDATES`` per inverse problem and
:data:`MAX_PROPOSALS` entries per example.

The on-line learner (:mod:`.online`) proposes entries for any span, not only unknown tokens:

* :func:`inverse_genlex` — inverse-λ over a beam chart (as NL2KR): the known items of a
  target-constrained chart over the current lexicon are split off the target meaning: when the
  target of a span is H and a neighbouring known item has meaning G, the rest of the span gets
  F with F(G) = H (``solve_function``) or G' with F(G') = H (``solve_argument``), for
  application and composition, recursively down to spans of ``max_words`` tokens;
* :func:`template_genlex` — Zettlemoyer & Collins (2005): every span of up to ``max_words``
  tokens paired with every (category, meaning) template the target triggers (the templates
  are the data's: ``reasoner.spf.templates`` for GeoQuery).
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass, replace

from .. import logic
from ..errors import CCGParseError, LexiconError, MirrorError
from ..logic import Lam, Term, Var, free_variables
from ..logic.unify import solve_argument, solve_function
from . import semantics as sem
from .beam import ChartPolicy
from .category import Functor, parse_category
from .chart import build_chart
from .inverse import canonical, inverse_left, inverse_right
from .lexicon import LexicalEntry, Lexicon
from .pccg import derivations

__all__ = [
    "KINDS",
    "MAX_DERIVATIONS",
    "MAX_PROPOSALS",
    "MAX_SPLITS",
    "GenlexResult",
    "candidates",
    "generated_tokens",
    "genlex",
    "inverse_genlex",
    "is_identity",
    "openers",
    "slashes",
    "split_seed",
    "template_genlex",
    "unknown_tokens",
]

MAX_DERIVATIONS = 64
MAX_SPLITS = 6
MAX_PROPOSALS = 12
_INVERTIBLE = {">", "<"}


@dataclass(frozen=True)
class GenlexResult:
    """The entries proposed for one example (sorted), or ``reason`` why there are none."""
    entries: tuple[LexicalEntry, ...]
    reason: str | None = None



def split_seed(seed: Lexicon) -> tuple[Lexicon, tuple]:
    """The seed without its template-less generators, and their (regex, category) pairs:
    the categories an unknown token may take."""
    syntax = tuple(g for g in seed.generators if g.template is None)
    base = replace(seed, generators=tuple(g for g in seed.generators if g.template is not None))
    return base, syntax


def unknown_tokens(base: Lexicon, tokens) -> list[str]:
    """Distinct tokens (in order) with neither an entry nor a templated generator."""
    out: list[str] = []
    for t in tokens:
        if t in out:
            continue
        try:
            base.lookup(t)
        except CCGParseError:
            out.append(t)
    return out


def generated_tokens(base: Lexicon, tokens) -> list[str]:
    """Distinct tokens (in order) with no written entry that only ``base``'s templated
    generators give entries: a generator is the parser's fallback for a word, not knowledge of
    it, so GENLEX may learn such a word (see :func:`genlex`)."""
    out: list[str] = []
    for t in tokens:
        if t not in out and not base.entries_for(t) and base.generated(t):
            out.append(t)
    return out


def genlex(seed: Lexicon, tokens, meaning, *, max_unknown: int = 2,
           syntax: tuple | None = None) -> GenlexResult:
    """Propose entries for the unknown tokens of ``tokens`` so that the sequence can mean
    ``meaning`` (see the module docstring). ``seed`` may still hold its template-less
    generators; ``syntax`` overrides them.

    The unknown tokens are those with no entry at all. When every token has one but some only
    from a templated generator (``generator /…/ := (AP\\NP)/NP : \\y.\\x.<lower>(x,y)``, the
    parser's fallback), the smallest sets of those tokens (one, then two … up to
    ``max_unknown``) whose generated entries are replaced by unknowns are tried, each token
    with the categories of the generators that match it: so a seed whose generators cover
    every word still learns a new verb's meaning."""
    if syntax is None:
        base, syntax = split_seed(seed)
    else:
        base = seed
    tokens = tuple(tokens)
    target = sem.normalize(logic.parse(meaning) if isinstance(meaning, str) else meaning)
    unknown = unknown_tokens(base, tokens)
    if not unknown:
        return _genlex_generated(base, tokens, target, max_unknown, syntax)
    if len(unknown) > max_unknown:
        return GenlexResult((), f"{len(unknown)} unknown tokens ({', '.join(unknown)}); "
                                f"GENLEX splits at most {max_unknown}")
    options = []
    for tok in unknown:
        cats = [g.category for g in syntax if g.regex.fullmatch(tok)]
        if not cats:
            return GenlexResult((), f"no category for the unknown token {tok!r} "
                                    f"(no template-less generator matches it)")
        options.append(sorted(set(cats), key=str))
    found = _induce(base, tokens, target, unknown, options)
    if not found:
        return GenlexResult((), "inverse-λ found no meaning for "
                                + ", ".join(repr(t) for t in unknown) + " that derives the annotation")
    return _result(found)


def _genlex_generated(base: Lexicon, tokens, target, max_unknown: int, syntax) -> GenlexResult:
    """:func:`genlex` when every token has an entry: over the tokens only generators cover."""
    generated = generated_tokens(base, tokens)
    if not generated:
        return GenlexResult((), "no unknown token: every token already has entries")

    def categories(tok):
        cats = {g.category for g in syntax if g.regex.fullmatch(tok)}
        cats.update(e.category for e in base.generated(tok))
        return sorted(cats, key=str)

    for size in range(1, min(max_unknown, len(generated)) + 1):
        found: dict = {}
        for subset in itertools.combinations(generated, size):
            for key, e in _induce(base, tokens, target, list(subset), [categories(t) for t in subset]).items():
                found.setdefault(key, e)
        if found:
            return _result(found)
    gens = "; ".join(f"{t!r} by " + " and ".join(str(g) for g in base.generators
                                                 if g.generate(t, base.types) is not None)
                     for t in generated)
    return GenlexResult((), "every token has an entry, "
                            + ", ".join(repr(t) for t in generated) + " only a generated one ("
                            + gens + "), and inverse-λ found no meaning for "
                            + ("it" if len(generated) == 1 else f"any {min(max_unknown, len(generated))} of them")
                            + " that derives the annotation")


def _result(found: dict) -> GenlexResult:
    kept = list(found.values())[:MAX_PROPOSALS]          # discovery order: most general first
    return GenlexResult(tuple(sorted(kept, key=lambda e: (e.word, str(e.category), str(e.semantics)))))


def _induce(base: Lexicon, tokens, target, unknown: list, options: list) -> dict:
    """Entries for the ``unknown`` tokens (each with its candidate categories in ``options``)
    found by inverse-λ, keyed (word, category, semantics), in discovery order."""
    found: dict = {}
    for cats in itertools.product(*options):
        metas = {}
        placeholders = []
        for n, (tok, cat) in enumerate(zip(unknown, cats, strict=True)):
            v = Var(f"U{n}")
            metas[v.name] = (tok, cat)
            placeholders.append(LexicalEntry(tok, cat, v))
        try:
            lex = base.with_entries(*placeholders)
            chart = build_chart(lex, tokens)
        except MirrorError:
            continue
        for root in chart.roots():
            for d in derivations(chart, root, limit=MAX_DERIVATIONS):
                if not _invertible(d):
                    continue
                for sol in _solve(d, target, metas, lex):
                    if set(sol) != set(metas) or not _check(root.sem, sol, target):
                        continue
                    for name, term in sol.items():
                        tok, cat = metas[name]
                        e = _entry(base, tok, cat, canonical(term))
                        if e is not None:
                            found.setdefault((e.word, str(e.category), str(e.semantics)), e)
                    if len(found) >= MAX_PROPOSALS:
                        break
    return found


def _invertible(d) -> bool:
    if d.rule == "lex":
        return True
    if len(d.children) == 2 and d.rule not in _INVERTIBLE:
        return False
    if len(d.children) == 1 and d.rule.endswith("T"):
        return False
    return all(_invertible(c) for c in d.children)


def _metas_in(term, metas) -> bool:
    return term is not None and bool(logic.free_names(term) & set(metas))


def _solve(d, m: Term, metas: dict, lex: Lexicon) -> list[dict]:
    """Assignments of the unknowns under ``d`` making it mean ``m``."""
    if d.rule == "lex":
        if type(d.semantics) is Var and d.semantics.name in metas:
            return [{d.semantics.name: m}]
        return [{}] if logic.alpha_equivalent(sem.normalize(d.semantics), m) else []
    if len(d.children) == 1:
        rule = next((u for u in lex.unary if u.name == d.rule), None)
        if rule is None:
            return []
        if rule.semantics is None:
            return _solve(d.children[0], m, metas, lex)
        return [s for g in inverse_right(m, rule.semantics) for s in _solve(d.children[0], g, metas, lex)]
    fn, arg = d.children if d.rule == ">" else (d.children[1], d.children[0])
    out: list[dict] = []
    if not _metas_in(arg.semantics, metas):
        for f in inverse_left(m, arg.semantics):
            out.extend(_solve(fn, f, metas, lex))
    elif not _metas_in(fn.semantics, metas):
        for g in inverse_right(m, fn.semantics):
            out.extend(_solve(arg, g, metas, lex))
    else:
        for g in _splits(m):
            for f in inverse_left(m, g):
                for a in _solve(arg, g, metas, lex):
                    for b in _solve(fn, f, metas, lex):
                        merged = _merge(a, b)
                        if merged is not None:
                            out.append(merged)
    return out


def _splits(m: Term) -> list[Term]:
    """Closed terms in argument positions of ``m``, outermost first (bounded)."""
    from collections import deque
    seen: list[Term] = []
    queue = deque([m])
    while queue:
        t = queue.popleft()
        if type(t) is logic.App:
            _head, args = logic.uncurry(t)
            for a in args:
                if not logic.free_names(a) and a not in seen:
                    seen.append(a)
            queue.extend(args)
        else:
            queue.extend(t.children())
    return seen[:MAX_SPLITS]


def _merge(a: dict, b: dict) -> dict | None:
    out = dict(a)
    for k, v in b.items():
        if k in out and not logic.alpha_equivalent(out[k], v):
            return None
        out[k] = v
    return out


def _check(root_sem: Term, sol: dict, target: Term) -> bool:
    got = sem.normalize(logic.substitute_many(root_sem, {Var(k): v for k, v in sol.items()}))
    return logic.alpha_equivalent(got, target)


def _entry(base: Lexicon, tok: str, cat, term: Term) -> LexicalEntry | None:
    """A type-checked entry, or None when the meaning does not fit the category."""
    try:
        lex = base.with_entries(LexicalEntry(tok, cat, sem.normalize(term)))
    except (LexiconError, MirrorError):
        return None
    return lex.entries[-1]


# ============================================================================ over a beam chart

def template_genlex(tokens, templates, max_words: int = 3) -> list[LexicalEntry]:
    """ZC05 GENLEX: every span of ≤ ``max_words`` tokens × every (category, meaning) of
    ``templates``."""
    tokens = tuple(tokens)
    out = []
    for i in range(len(tokens)):
        for j in range(i + 1, min(len(tokens), i + max_words) + 1):
            phrase = " ".join(tokens[i:j])
            for cat, m in templates:
                out.append(LexicalEntry(phrase, cat, m, provenance="template"))
    return out


def _known(lexicon, tokens, target, weights, beam, typed=None, unary=(), rules=None) -> dict:
    """Items over every span from a target-constrained beam chart of the current lexicon."""
    chart = build_chart(lexicon, tokens, weights=weights, rules=rules,
                        policy=ChartPolicy(beam=beam, skip=False, target=target, typed=typed,
                                           unary=unary))
    return {span: list(cell.values())[:8] for span, cell in chart.cells.items() if cell}


def _split(h: Term, cat, known, known_left: bool, solved=None):
    """Categories and meanings for the unknown side, given the known neighbour. ``solved``: a
    dict remembering the inverse-λ solutions per (H, G) (one search meets the same pair under
    many categories and spans)."""
    out = []
    kc, g = known.cat, known.sem
    slash = "\\" if known_left else "/"
    fns = args = None
    if solved is not None:
        fns, args = solved.get((h, g), (None, None))
    # unknown side is the function, known side its argument: F(G) = H
    if fns is None:
        fns = solve_function(h, g, limit=2)
    for fn in fns:
        out.append((Functor(cat, slash, kc), fn))
    # known side is the function X/Y (or X\Y) whose result is cat: F(G') = H
    if kc.is_functor and kc.result == cat and kc.slash == ("/" if known_left else "\\"):
        if args is None:
            args = (solve_argument(h, g),)
        if args[0] is not None:
            out.append((kc.arg, args[0]))
    if solved is not None:
        solved[(h, g)] = (fns, args)
    return out


def is_identity(t: Term) -> bool:
    """Is ``t`` the identity ``λx.x``?"""
    return type(t) is Lam and t.body == t.var


def inverse_genlex(lexicon, tokens, target: Term, weights: dict, *, max_words: int = 3,
                   beam: int = 20, depth: int = 3, roots=("S",),
                   max_nodes: int = 400, typed=None, unary=(),
                   rules=(">", "<", ">B", "<B"), solved: dict | None = None) -> list[LexicalEntry]:
    """Inverse-λ GENLEX: entries for unknown spans found by splitting known items off the
    target, recursively (``depth`` splits), keeping spans of ≤ ``max_words`` tokens; at most
    ``max_nodes`` (span, category, meaning) goals are expanded (a bound on the search).
    ``typed``, ``unary``, ``rules``: for the known items' beam chart (see
    :class:`.beam.ChartPolicy`). ``solved``: a dict the caller keeps across searches, of the
    inverse-λ solutions per (H, G) (``solve_function`` and ``solve_argument`` are functions of
    the two terms alone; default: one for this search)."""
    tokens = tuple(tokens)
    known = _known(lexicon, tokens, target, weights, beam, typed, unary, rules)
    out: dict[LexicalEntry, None] = {}
    seen = set()
    if solved is None:
        solved = {}   # (H, G) -> inverse-λ solutions

    def go(i, j, cat, h, d):
        key = (i, j, cat, sem.key(h))
        if key in seen or len(seen) >= max_nodes:
            return
        seen.add(key)
        if j - i <= max_words:
            out[LexicalEntry(" ".join(tokens[i:j]), cat, h, provenance="inverse")] = None
        if d == 0:
            return
        for k in range(i + 1, j):
            for (ki, kj), unk in (((i, k), (k, j)), ((k, j), (i, k))):
                items = known.get((ki, kj), ())
                for it in items[:3]:
                    try:
                        splits = _split(h, cat, it, ki == i, solved)
                    except (MirrorError, RecursionError, ValueError):
                        continue
                    # passing through an identity (the, of, is) costs no depth
                    cost = 0 if is_identity(it.sem) else 1
                    for c2, m2 in splits:
                        if free_variables(m2):
                            continue
                        go(unk[0], unk[1], c2, m2, d - cost)

    for r in roots:
        go(0, len(tokens), parse_category(r), target, depth)
    return list(out)


# ============================================================================ the on-line proposals

#: The GENLEX kinds tried in turn for each ``Settings.genlex`` of the on-line learner
#: (:mod:`.online`): the first whose candidates let the constrained parse reach the target wins.
KINDS = {"inverse": ("inverse",), "template": ("template",),
         "inverse+template": ("inverse", "inverse|template"),
         "factored": ("factored", "inverse", "template")}


def slashes(cat) -> int:
    """How many slashes a category has (``(S\\NP)/NP``: 2)."""
    return 0 if cat.is_atom else 1 + slashes(cat.result) + slashes(cat.arg)


def openers(tokens, heads, max_words: int) -> list[LexicalEntry]:
    """The seed's constant-free sentence heads ``heads`` ((category, meaning) pairs, such as
    ``show :- S/N : λf.f``) for the first one to ``max_words`` tokens: "name", "give me",
    "can you tell me" open a sentence."""
    return [LexicalEntry(" ".join(tokens[:j]), cat, m, provenance="opener")
            for j in range(1, min(len(tokens), max_words) + 1) for cat, m in heads]


def candidates(kind: str, lex, ex, weights, s, factored: bool, memo: dict, heads=(),
               typed=None, unary=(), *, templates, rules,
               solved: dict | None = None) -> list[LexicalEntry]:
    """The on-line learner's GENLEX entries of one ``kind`` (see :data:`KINDS`) for one
    example ``ex`` (``tokens``, ``semantics``): ``inverse`` (:func:`inverse_genlex` over the
    beam chart of ``lex`` with ``rules``, ``typed``, ``unary``; categories of at most
    ``s.max_slashes`` slashes), ``template`` (:func:`template_genlex` over
    ``templates(meaning)``, the data's templates), ``inverse|template`` (both, and the sentence
    ``heads`` as :func:`openers`), ``factored`` (new lexemes of a factored ``lex``
    with its templates). ``s``: the learner's settings (``max_words``, ``max_slashes``,
    ``inverse_depth``, ``roots``); ``factored``: give the entries in factored form
    (:func:`.factored.as_factored`); ``memo``: kind → entries, for this example; ``solved``:
    :func:`inverse_genlex`'s memo of inverse-λ solutions, kept by the caller across examples."""
    if kind in memo:
        return memo[kind]
    if kind == "inverse|template":   # both at once: one word by a split, another by a template
        out = (candidates("inverse", lex, ex, weights, s, factored, memo, typed=typed,
                          unary=unary, templates=templates, rules=rules, solved=solved)
               + candidates("template", lex, ex, weights, s, factored, memo,
                            templates=templates, rules=rules)
               + openers(ex.tokens, heads, s.max_words))
    elif kind == "factored":
        out = lex.entries_for(lex.candidate_lexemes(ex.tokens, ex.semantics, s.max_words))
    else:
        if kind == "template":
            cands = template_genlex(ex.tokens, templates(ex.semantics), s.max_words)
        else:
            cands = [e for e in inverse_genlex(lex, ex.tokens, ex.semantics, weights,
                                               max_words=s.max_words, depth=s.inverse_depth,
                                               typed=typed, unary=unary, rules=rules,
                                               roots=tuple(s.roots.split()), solved=solved)
                     if slashes(e.category) <= s.max_slashes]
        if factored:
            # late: it reads the GeoQuery adapter (spf)
            from .factored import as_factored
            out = as_factored(cands, kind)
        else:
            out = cands
    memo[kind] = out
    return out

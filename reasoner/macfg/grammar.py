"""MACFG grammars as data: parse, validate and print the grammar-file format (grammar_file.lark).

A grammar is a start symbol, ordered rules ``lhs -> rhs [p]`` and, for probabilistic grammars, a
``sentence`` layout saying which token positions a visual sentence fills. Right-hand symbols are
nonterminals, ``'terminals'`` or ``@slots``: a slot stands for an observation category (``@hand``,
``@object``, ``@action`` for the on-line parser) or a belief slot of a visual sentence
(``@left_grasp`` …, whose labels take their probability from the sentence's belief).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property, lru_cache
from importlib import resources
from pathlib import Path

from lark import Lark, Transformer, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from ..errors import GrammarError, lark_expected, lark_found
from ..fileio import read_text

__all__ = ["Symbol", "Rule", "Grammar", "parse_grammar", "load_grammar", "MACFG", "PMACFG"]

SUM_TOLERANCE = 1e-9


@dataclass(frozen=True, order=True)
class Symbol:
    """A right-hand-side symbol: ``kind`` is ``nonterminal``, ``terminal`` or ``slot``."""
    kind: str
    name: str

    def __str__(self) -> str:
        return {"nonterminal": self.name, "terminal": f"'{self.name}'", "slot": f"@{self.name}"}[self.kind]


@dataclass(frozen=True)
class Rule:
    """``lhs -> rhs`` with an optional probability (``None`` for slot rules and plain CFGs)."""
    lhs: str
    rhs: tuple[Symbol, ...]
    prob: float | None = None
    line: int | None = field(default=None, compare=False, hash=False)

    @property
    def is_lexical(self) -> bool:
        return len(self.rhs) == 1 and self.rhs[0].kind != "nonterminal"

    def __str__(self) -> str:
        rhs = " ".join(str(s) for s in self.rhs)
        return f"{self.lhs} -> {rhs}" + (f" [{self.prob!r}]" if self.prob is not None else "")


@dataclass(frozen=True)
class Grammar:
    """A validated (probabilistic) MACFG; build it with ``parse_grammar`` or ``load_grammar``."""
    start: str
    rules: tuple[Rule, ...]
    sentence: tuple[Symbol, ...] = ()
    source: str | None = field(default=None, compare=False)

    @property
    def probabilistic(self) -> bool:
        return any(r.prob is not None for r in self.rules)

    @cached_property
    def nonterminals(self) -> tuple[str, ...]:
        seen: dict[str, None] = {}
        for r in self.rules:
            seen.setdefault(r.lhs)
        return tuple(seen)

    def rules_for(self, lhs: str) -> tuple[Rule, ...]:
        return tuple(r for r in self.rules if r.lhs == lhs)

    @cached_property
    def binary(self) -> tuple[Rule, ...]:
        return tuple(r for r in self.rules if not r.is_lexical)

    @cached_property
    def lexical(self) -> tuple[Rule, ...]:
        return tuple(r for r in self.rules if r.is_lexical)

    def preterminal_of_slot(self, slot: str) -> str | None:
        """The left-hand side of the first rule ``X -> @slot`` (``None`` when there is none)."""
        for r in self.lexical:
            if r.rhs[0] == Symbol("slot", slot):
                return r.lhs
        return None

    def preterminal_of_word(self, word: str) -> str | None:
        """The left-hand side of the first rule ``X -> 'word'``."""
        for r in self.lexical:
            if r.rhs[0] == Symbol("terminal", word):
                return r.lhs
        return None

    def with_rules(self, *rules: Rule | str) -> "Grammar":
        """A new grammar with extra rules (text like ``"HP -> E AP"`` is parsed), validated."""
        extra = []
        for r in rules:
            if isinstance(r, str):
                extra.extend(parse_grammar(f"start {self.start}\n{r}\n", source="<rule>", validate=False).rules)
            else:
                extra.append(r)
        g = Grammar(self.start, self.rules + tuple(extra), self.sentence, self.source)
        validate_grammar(g)
        return g

    def __str__(self) -> str:
        lines = [f"start {self.start}"]
        if self.sentence:
            lines.append("sentence " + " ".join(str(s) for s in self.sentence))
        for lhs in self.nonterminals:
            alts = [" ".join(str(s) for s in r.rhs) + (f" [{r.prob!r}]" if r.prob is not None else "")
                    for r in self.rules_for(lhs)]
            lines.append(f"{lhs} -> " + " | ".join(alts))
        return "\n".join(lines) + "\n"


@lru_cache(maxsize=1)
def _parser() -> Lark:
    text = resources.files(__package__).joinpath("grammar_file.lark").read_text(encoding="utf-8")
    return Lark(text, parser="lalr", propagate_positions=True, maybe_placeholders=False)


class _ToGrammar(Transformer):
    def __init__(self):
        super().__init__()
        self.start_symbol: str | None = None
        self.sentence: tuple[Symbol, ...] = ()
        self.rules: list[Rule] = []

    def start_decl(self, items):
        self.start_symbol = str(items[0])

    def sentence_decl(self, items):
        self.sentence = tuple(items)

    def literal(self, items):
        return Symbol("terminal", str(items[0])[1:-1])

    terminal = literal

    def slot(self, items):
        return Symbol("slot", str(items[0]))

    def nonterminal(self, items):
        return Symbol("nonterminal", str(items[0]))

    def probability(self, items):
        return float(items[0])

    def alternative(self, items):
        prob = items[-1] if isinstance(items[-1], float) else None
        symbols = tuple(i for i in items if isinstance(i, Symbol))
        return symbols, prob

    @v_args(meta=True)
    def rule(self, meta, items):
        lhs = str(items[0])
        for symbols, prob in items[1:]:
            self.rules.append(Rule(lhs, symbols, prob, meta.line))


# grammar_file.lark's regex terminals in the format's words (error messages)
_TERMINAL_WORDS = {"NAME": "a symbol name", "TERMINAL": "a 'quoted' terminal", "NUMBER": "a probability"}


def parse_grammar(text: str, source: str = "<grammar>", validate: bool = True) -> Grammar:
    """Parse grammar-file text; syntax and validation errors are ``GrammarError`` with a location."""
    try:
        tree = _parser().parse(text if text.endswith("\n") else text + "\n")
    except UnexpectedInput as exc:
        what = "unexpected end of file" if isinstance(exc, UnexpectedEOF) else (
            f"unexpected {lark_found(exc, text)}" if isinstance(exc, UnexpectedToken) else
            f"unexpected character {text[exc.pos_in_stream]!r}" if isinstance(exc, UnexpectedCharacters) else "syntax error")
        if isinstance(exc, UnexpectedToken):
            exp = lark_expected(exc.expected, _parser(), _TERMINAL_WORDS)
            what += f"; {exp}" if exp else ""
        raise GrammarError(what, source=source, line=getattr(exc, "line", None),
                           column=getattr(exc, "column", None), text=text) from None
    build = _ToGrammar()
    build.transform(tree)
    if build.start_symbol is None:
        raise GrammarError("no 'start SYMBOL' line", source=source)
    g = Grammar(build.start_symbol, tuple(build.rules), build.sentence, source)
    if validate:
        validate_grammar(g)
    return g


def validate_grammar(g: Grammar) -> None:
    """Every nonterminal defined and reachable; binary or lexical rules; probabilities sum to 1."""
    def fail(msg, rule=None):
        raise GrammarError(msg, source=g.source, line=rule.line if rule else None)

    defined = set(g.nonterminals)
    if g.start not in defined:
        fail(f"start symbol {g.start!r} has no rules")
    for r in g.rules:
        kinds = [s.kind for s in r.rhs]
        if len(r.rhs) == 1 and kinds[0] == "nonterminal":
            fail(f"unary rule '{r}' is not supported (rules are binary 'X -> Y Z' or lexical 'X -> @slot' / \"X -> 'word'\")", r)
        if len(r.rhs) > 2:
            fail(f"rule '{r}' has {len(r.rhs)} symbols; rules are binary or lexical", r)
        if len(r.rhs) == 2 and kinds != ["nonterminal", "nonterminal"]:
            fail(f"rule '{r}' mixes terminals into a binary rule", r)
        for s in r.rhs:
            if s.kind == "nonterminal" and s.name not in defined:
                fail(f"nonterminal {s.name!r} in '{r}' has no rules", r)
        if r.prob is not None and not (0.0 < r.prob <= 1.0):
            fail(f"probability of '{r}' must be in (0, 1]", r)
        if r.prob is not None and r.rhs[0].kind == "slot":
            fail(f"slot rule '{r}' takes its probabilities from the observation's belief; drop [{r.prob}]", r)
    seen, todo = {g.start}, [g.start]
    while todo:
        for r in g.rules_for(todo.pop()):
            for s in r.rhs:
                if s.kind == "nonterminal" and s.name not in seen:
                    seen.add(s.name)
                    todo.append(s.name)
    unreachable = [n for n in g.nonterminals if n not in seen]
    if unreachable:
        fail(f"nonterminal(s) {', '.join(unreachable)} not reachable from start symbol {g.start!r}")
    if g.probabilistic:
        for lhs in g.nonterminals:
            rules = g.rules_for(lhs)
            slots = [r for r in rules if r.rhs[0].kind == "slot"]
            if slots and len(slots) != len(rules):
                fail(f"{lhs}: a slot rule cannot share its left-hand side with other rules in a PCFG", slots[0])
            if slots:
                continue
            missing = [r for r in rules if r.prob is None]
            if missing:
                fail(f"rule '{missing[0]}' has no probability in a probabilistic grammar", missing[0])
            total = math.fsum(r.prob for r in rules)
            if abs(total - 1.0) > SUM_TOLERANCE:
                fail(f"probabilities of {lhs} sum to {total!r}, not 1", rules[0])
    for s in g.sentence:
        if s.kind == "slot" and g.preterminal_of_slot(s.name) is None:
            fail(f"sentence position @{s.name} has no rule 'X -> @{s.name}'")
        if s.kind == "terminal" and g.preterminal_of_word(s.name) is None:
            fail(f"sentence position '{s.name}' has no rule \"X -> '{s.name}'\"")


def load_grammar(name_or_path: str | Path = "macfg") -> Grammar:
    """A shipped grammar by name (``macfg``, ``pmacfg``) or a grammar file by path."""
    p = Path(name_or_path)
    if p.suffix == "" and not p.exists():
        res = resources.files(__package__).joinpath(f"{name_or_path}.macfg")
        if not res.is_file():
            raise GrammarError(f"no shipped grammar {str(name_or_path)!r} (shipped: macfg, pmacfg)")
        return parse_grammar(res.read_text(encoding="utf-8"), source=f"{name_or_path}.macfg")
    return parse_grammar(read_text(p), source=str(p))


@lru_cache(maxsize=None)
def _shipped(name: str) -> Grammar:
    return load_grammar(name)


def MACFG() -> Grammar:  # noqa: N802 - the grammar's name
    """The on-line MACFG of SPEC §2 (shipped file ``macfg.macfg``)."""
    return _shipped("macfg")


def PMACFG() -> Grammar:  # noqa: N802
    """The probabilistic MACFG of SPEC §3 (shipped file ``pmacfg.macfg``)."""
    return _shipped("pmacfg")

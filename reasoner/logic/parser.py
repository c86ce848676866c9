"""Parsing λ-terms from text: the grammar ``syntax.lark`` (and ``syntax_wide.lark``) is the
specification, ``reader.read`` the hand-written reader that runs it.

The reader (operator precedence over an explicit stack, nothing recurses) builds a term with the
builders below; a text it rejects is re-parsed by lark's LALR parser of the same grammar, which
finds and describes the error (so lark is imported only on that path). lark's parser builds the
same terms through the same builders (inline callbacks); ``tests/logic/test_reader_differential.py``
checks that the two agree, tree for tree and error for error.
"""
from __future__ import annotations

import re
from functools import lru_cache
from pathlib import Path

from ..errors import ParseError, lark_terminal_words
from .reader import name_leaf as _name
from .reader import read
from .terms import (
    RESERVED,
    VARIABLE_NAME,
    All,
    And,
    Eq,
    Exists,
    Iff,
    Imp,
    Lam,
    Or,
    Term,
    Var,
    mk_app,
    mk_binary,
    mk_binder,
    mk_leaf,
    mk_not,
)

__all__ = ["parse"]

_GRAMMARS = {"nltk": Path(__file__).with_name("syntax.lark"),
             "wide": Path(__file__).with_name("syntax_wide.lark")}
SCOPES = tuple(_GRAMMARS)

_DISPLAY = {
    "NAME": "a name", "_LPAR": "'('", "_RPAR": "')'", "_COMMA": "','", "_DOT": "'.'",
    "_AND": "'&'", "_OR": "'|'", "_IMP": "'->'", "_IFF": "'<->'", "_EQ": "'='", "_NEQ": "'!='",
    "_NOT": "'-'", "_LAMBDA": "'\\'", "_ALL": "'all'", "_EXISTS": "'exists'", "_FORALL": "'forall'", "_EXIST": "'exist'",
    "_SOME": "'some'", "_ALL_U": "'∀'", "_EXISTS_U": "'∃'", "$END": "end of input",
}


def _rebind(body: Term, name: str) -> Term:
    """Turn free ``Const(name)`` in ``body`` into ``Var(name)`` (a binder with a constant-like name)."""
    from .ops import rename_constants
    return rename_constants(body, {name: Var(name)})


def _bind(cls, names, body):
    for tok in reversed(names):
        name = str(tok)
        if not VARIABLE_NAME.match(name):
            body = _rebind(body, name)
        body = mk_binder(cls, _name(name), body) if VARIABLE_NAME.match(name) else \
            mk_binder(cls, mk_leaf(Var, name), body)
    return body


def _pred(tok, args):
    term = _name(tok)
    for a in args:
        term = mk_app(term, a)
    return term


def _apply(fn, args):
    for a in args:
        fn = mk_app(fn, a)
    return fn


# one builder per named rule of syntax.lark; each takes the rule's kept children
_BUILDERS = {
    "name": _name,
    "pred": _pred,
    "apply": _apply,
    "args": lambda *items: items,
    "vars": lambda *toks: toks,
    "not_": mk_not,
    "lam": lambda names, body: _bind(Lam, names, body),
    "all_": lambda names, body: _bind(All, names, body),
    "exists_": lambda names, body: _bind(Exists, names, body),
    "and_": lambda a, b: mk_binary(And, a, b),
    "or_": lambda a, b: mk_binary(Or, a, b),
    "imp": lambda a, b: mk_binary(Imp, a, b),
    "iff": lambda a, b: mk_binary(Iff, a, b),
    "eq": lambda a, b: mk_binary(Eq, a, b),
    "neq": lambda a, b: mk_not(mk_binary(Eq, a, b)),
}


@lru_cache(maxsize=None)
def _parser(scope: str = "nltk"):
    """lark's LALR parser of the grammar, building terms with the same builders (inline)."""
    from lark import Lark, Transformer, v_args

    class _Build(Transformer):
        pass

    for rule_name, fn in _BUILDERS.items():
        setattr(_Build, rule_name, staticmethod(fn))
    build = v_args(inline=True)(_Build)
    return Lark(_GRAMMARS[scope].read_text(encoding="utf-8"), parser="lalr", lexer="basic",
                transformer=build(), propagate_positions=False, maybe_placeholders=False)


_EXPR_START = {"NAME", "_LPAR", "_NOT", "_LAMBDA", "_ALL", "_EXISTS"}
_OPERATORS = {"_IFF", "_IMP", "_OR", "_AND", "_EQ", "_NEQ"}
_ALTERNATES = {"_FORALL": "_ALL", "_ALL_U": "_ALL", "_EXIST": "_EXISTS", "_SOME": "_EXISTS",
               "_EXISTS_U": "_EXISTS"}


def _expected(names) -> str:
    kinds = {_ALTERNATES.get(n, n) for n in names}
    shown = []
    if _EXPR_START <= kinds:
        kinds -= _EXPR_START
        shown.append("an expression")
    if "_IFF" in kinds:  # the loosest operator: LALR reduced a term that any operator could extend
        kinds -= _OPERATORS
        shown.append("an operator (& | -> <-> = !=)")
    shown += sorted(lark_terminal_words(n, None, _DISPLAY) for n in kinds)  # never a raw terminal name
    if not shown:
        return ""
    return "expected " + ", ".join(shown)


def parse(text: str, source: str | None = None, *, scope: str = "nltk") -> Term:
    """Parse a λ-term (ASCII NLTK notation or Unicode); bad text raises ``ParseError``.

    ``scope="nltk"`` (default): nltk.sem.logic's precedence, a binder's body is the next primary
    (``\\x.P(x) & Q`` is ``(\\x.P(x)) & Q``). ``scope="wide"``: a binder's body extends as far
    right as possible (``\\x.P(x) & Q`` is ``\\x.(P(x) & Q)``), the notation of the project's
    lexicon files, axioms and goals. Canonical printing parenthesises so it reads back the same
    under both."""
    if scope not in _GRAMMARS:
        raise ValueError(f"scope must be one of {', '.join(_GRAMMARS)}, not {scope!r}")
    if not isinstance(text, str):
        if not is_nltk_expression(text):
            raise TypeError(f"parse() needs a str (or an nltk.sem.logic Expression), got {type(text).__name__}")
        text, scope = str(text), "nltk"   # NLTK prints its own notation (narrow scope)
    if not text.strip():
        raise ParseError("empty λ-term: expected an expression", source=source, line=1, column=1,
                         text=text)
    result = read(text, scope == "wide")
    if result is not None:
        return result
    from lark.exceptions import UnexpectedInput
    try:  # lark's own parser finds and describes the error
        return _parser(scope).parse(text)
    except UnexpectedInput as exc:
        raise _word_operator_hint(_error(exc, text, source), text) from None


def is_nltk_expression(value) -> bool:
    """An ``nltk.sem.logic.Expression`` (told by its class, without importing nltk)."""
    return any(c.__name__ == "Expression" and c.__module__ == "nltk.sem.logic" for c in type(value).__mro__)


# NLTK's word operators; they are names in this notation (``not(x)`` applies a constant ``not``,
# generators make constants of words such as "and"), so they get a hint rather than a meaning
_WORD_OPERATORS = {"and": "&", "or": "|", "not": "-", "implies": "->", "iff": "<->"}
_BARE_WORD = re.compile(r"(?<![A-Za-z0-9_?@'])(and|or|not|implies|iff)(?![A-Za-z0-9_?@'(])")


def _word_operator_hint(err: ParseError, text: str) -> ParseError:
    words = sorted(set(_BARE_WORD.findall(text)), key=list(_WORD_OPERATORS).index)
    if not words:
        return err
    how = ", ".join(f"{w!r} as {_WORD_OPERATORS[w]!r}" for w in words)
    return ParseError(f"{err.message} (NLTK's word operators are symbols here: write {how})",
                      source=err.source, line=err.line, column=err.column, text=err.text)


def _error(exc, text: str, source: str | None) -> ParseError:
    """The ParseError for lark's ``UnexpectedInput`` ``exc`` on ``text``."""
    from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedToken
    line, column = getattr(exc, "line", None), getattr(exc, "column", None)
    if isinstance(exc, UnexpectedCharacters):
        ch = text[exc.pos_in_stream] if exc.pos_in_stream < len(text) else ""
        what = "unknown operator" if ch in "[]{}~#$%*+/;:<>`\"" else "unexpected character"
        msg = (f"{what} {ch!r}: expected a name or one of ( ) , . \\ - & | -> <-> = != "
               f"all exists (or λ ¬ ∧ ∨ → ↔ ∀ ∃ ≠)")
        return ParseError(msg, source=source, line=line, column=column, text=text)
    if isinstance(exc, UnexpectedEOF) or (isinstance(exc, UnexpectedToken) and exc.token.type == "$END"):
        lines = text.splitlines() or [""]
        line, column = len(lines), len(lines[-1]) + 1
        exp = _expected(exc.expected)
        opened = text.count("(") - text.count(")")
        hint = f" ({opened} unclosed '(')" if opened > 0 else ""
        return ParseError(f"unexpected end of input{hint}; {exp}", source=source, line=line,
                          column=column, text=text)
    tok = exc.token
    exp = _expected(exc.expected)
    if str(tok) in RESERVED and "NAME" in exc.expected:
        msg = f"{str(tok)!r} is a reserved word and cannot be used as a name; {exp}"
    elif tok.type == "_DOT" and "NAME" in exc.expected:
        msg = f"a binder needs at least one variable before '.'; {exp}"
    elif tok.type == "_RPAR" and text[:tok.start_pos + 1].count(")") > text[:tok.start_pos].count("("):
        msg = f"unbalanced ')': no '(' to close; {exp}"
    else:
        msg = f"unexpected {str(tok)!r}; {exp}"
    return ParseError(msg, source=source, line=tok.line, column=tok.column, text=text)

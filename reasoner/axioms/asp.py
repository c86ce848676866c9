"""Thin helpers over clingo: the shipped encodings, deterministic controls, symbols as text, and
the one identifier rule of the ASP boundary.

Every name that enters a generated ASP program (objects, predicates, action names, constants of
goals, axioms, meanings, facts and episodes) passes ``check_name``: an ASCII identifier clingo
reads as a constant (``[a-z][A-Za-z0-9_']*``, not ``not``) or a non-negative integer. Such a name
cannot carry ASP syntax (no ``)``, ``.``, ``#``, ``@``, quotes or spaces), so no text from the user
can add a rule, a directive or a call. ``@``-names are reserved for the reasoner's own context
functions (``@feasible``), which are reached only through ``Context`` (an allow-list). Bound
variables of λ-terms, goals and axioms are renamed to fresh ASP variables (``asp_variable``).
Only ``.lp`` files the user passes are raw ASP (trusted like code).
"""
from __future__ import annotations

import re
from collections.abc import Callable, Iterable
from functools import cache
from importlib import resources

import clingo

from ..errors import ReasoningError

__all__ = [
    "ASP_IDENTIFIER",
    "ENCODINGS",
    "HANDS",
    "Context",
    "asp_string",
    "asp_variable",
    "check_name",
    "check_object",
    "check_program",
    "comment",
    "constant",
    "encoding",
    "fact",
    "hand_constant",
    "hand_name",
    "is_identifier",
    "name_problem",
    "new_control",
    "parse_symbol",
    "sort_symbols",
    "term",
]

# The shipped encodings, in the order they are loaded.
ENCODINGS = ("time.lp", "thesis.lp", "commonsense.lp", "body.lp", "kinds.lp", "planning.lp")

# ASP constants for the robot's two hands, and the data model's names for them.
HANDS = {"left_hand": "LeftHand", "right_hand": "RightHand"}
_HAND_CONST = {v: k for k, v in HANDS.items()} | {"LH": "left_hand", "RH": "right_hand"}

ASP_IDENTIFIER = re.compile(r"[a-z][A-Za-z0-9_']*\Z")
_NUMBER = re.compile(r"(?:0|[1-9][0-9]{0,8})\Z")       # what clingo prints back unchanged
_ASP_VARIABLE = re.compile(r"[A-Z][A-Za-z0-9_']*\Z")
_RESERVED_WORDS = frozenset({"not"})
MAX_NAME = 256                                          # longest name accepted (characters)


def is_identifier(name: str) -> bool:
    """True for names clingo reads as a constant (ASCII, lower-case first letter, not ``not``)."""
    return isinstance(name, str) and len(name) <= MAX_NAME and ASP_IDENTIFIER.match(name) is not None \
        and name not in _RESERVED_WORDS


def name_problem(name, numbers: bool = True) -> str | None:
    """Why ``name`` is not an ASP constant (None when it is one)."""
    if not isinstance(name, str):
        return f"is a {type(name).__name__}, not text"
    if is_identifier(name) or (numbers and _NUMBER.match(name)):
        return None
    if not name:
        return "is empty"
    if len(name) > MAX_NAME:
        return f"is longer than {MAX_NAME} characters"
    if name in _RESERVED_WORDS:
        return "is a reserved word of ASP"
    if name.startswith("@"):
        return "starts with '@': @-names are reserved for the reasoner's own context functions"
    bad = next((c for c in name if not (c.isascii() and (c.isalnum() or c in "_'"))), None)
    if bad is not None and not bad.isascii():
        return (f"contains the non-ASCII character {bad!r} (names are ASCII letters, digits, '_' and "
                "\"'\", starting with a lower-case letter)")
    if bad is not None:
        return f"contains {bad!r} (names are ASCII letters, digits, '_' and \"'\", starting with a lower-case letter)"
    if name[0].isdigit():
        return "is neither a number nor a name (names start with a lower-case letter)"
    if name[0].isupper():
        return "starts with an upper-case letter (a variable in ASP); names start with a lower-case letter"
    return "does not start with a lower-case letter"


def check_name(name, what: str = "name", where: str = "", numbers: bool = True) -> str:
    """``name`` when it is an ASP constant; otherwise a ``ReasoningError`` naming it and why."""
    problem = name_problem(name, numbers)
    if problem is not None:
        raise ReasoningError(f"{what} {name!r}{' ' + where if where else ''} is not an ASP name: it {problem}")
    return name


def check_object(name, where: str = "") -> str:
    """An object's name: an ASP constant that is not one of the robot's hands."""
    check_name(name, "object", where)
    if name in HANDS:
        raise ReasoningError(f"object {name!r}{' ' + where if where else ''} is the name of the robot's "
                             f"{HANDS[name]}; the hands are not objects (rename the object)")
    return name


def constant(name: str | int | clingo.Symbol) -> clingo.Symbol:
    """A checked constant or number as a clingo symbol."""
    if isinstance(name, clingo.Symbol):
        return name
    if isinstance(name, int) and not isinstance(name, bool):
        return clingo.Number(name)
    check_name(name)
    return clingo.Number(int(name)) if name[:1].isdigit() else clingo.Function(name)


def term(pred: str, args=()) -> clingo.Symbol:
    """A checked ground term ``pred(args...)`` as a clingo symbol."""
    return clingo.Function(check_name(pred, "predicate", numbers=False), [constant(a) for a in args])


def fact(pred: str, *args: str | int | clingo.Symbol) -> str:
    """The text of one fact built with clingo's symbol API from checked names (``object(knife).``)."""
    return f"{term(pred, args)}."


def asp_string(text: str) -> str:
    """A quoted ASP string (escaped by clingo)."""
    return str(clingo.String(text))


def comment(text: str) -> str:
    """A one-line ``%`` comment: line breaks (which would end it) become spaces."""
    return "% " + re.sub(r"[\r\n\x0b\x0c\x1c-\x1e\x85\u2028\u2029]", " ", text)


def asp_variable(name: str, taken: Iterable[str] = ()) -> str:
    """A fresh ASP variable for a bound variable ``name`` (``x`` -> ``X``; ``_x``, ``?x``, ``x'`` and
    other names that are not ASP variables when capitalised -> ``V_x``-like names); never one of
    ``taken``."""
    stem = re.sub(r"[^A-Za-z0-9_]", "_", name) if isinstance(name, str) else "V"
    base = stem[:1].upper() + stem[1:] if stem[:1].isalpha() else "V" + stem
    if not _ASP_VARIABLE.match(base) or len(base) > MAX_NAME:
        base = "V"
    taken = set(taken)
    cand, i = base, 1
    while cand in taken:
        cand, i = f"{base}_{i}", i + 1
    return cand


class Context:
    """The grounding context: only the named functions can be called from ASP (``@name``).

    Any other ``@name`` (``@__class__``, ``@__init__``, a function of ``__main__``) is refused with a
    ``ReasoningError``; attributes of the Python object are never reachable."""

    def __init__(self, **functions: Callable):
        object.__setattr__(self, "_functions", dict(functions))

    def __getattribute__(self, name: str):
        functions = object.__getattribute__(self, "_functions")
        if name in functions:
            return functions[name]
        known = ", ".join(f"@{n}" for n in sorted(functions)) or "none"

        def refuse(*args):
            raise ReasoningError(f"@{name} is not a function of the reasoner (known: {known})")
        return refuse

    def __setattr__(self, name, value):
        raise AttributeError("a grounding context is immutable")


def hand_constant(name: str) -> str | None:
    """``LeftHand``/``LH``/``left_hand`` -> ``left_hand``; None for a non-hand."""
    if name in HANDS:
        return name
    return _HAND_CONST.get(name)


def hand_name(constant: str) -> str:
    return HANDS[constant]


@cache
def encoding(name: str) -> str:
    """The text of one shipped ``.lp`` file."""
    return resources.files(__package__).joinpath(name).read_text(encoding="utf-8")


def new_control(extra_args: tuple[str, ...] = ()) -> clingo.Control:
    """A control with deterministic settings (one thread, fixed seed); clingo's log is collected."""
    messages: list[str] = []

    def logger(code, message):  # keep clingo quiet; warnings are not errors for us
        messages.append(message)

    ctl = clingo.Control(["--seed=0", "-t1", "--warn=none", *extra_args], logger=logger, message_limit=50)
    ctl.messages = messages  # type: ignore[attr-defined]  (read by check_program)
    return ctl


def check_program(text: str, source: str = "<asp>") -> None:
    """Raise ``ReasoningError`` with clingo's own message when ``text`` is not valid ASP."""
    messages: list[str] = []
    try:
        ctl = clingo.Control(["--warn=none"], logger=lambda c, m: messages.append(m))
        ctl.add("check", [], text)
    except RuntimeError:
        detail = "; ".join(m.strip().replace("\n", " ") for m in messages) or "syntax error"
        raise ReasoningError(f"invalid ASP program: {detail}", source=source) from None


def parse_symbol(text: str) -> clingo.Symbol:
    """A ground term from its text (``on_top(cup,bowl)``)."""
    try:
        return clingo.parse_term(text)
    except RuntimeError:
        raise ReasoningError(f"not a ground ASP term: {text!r}") from None


def sort_symbols(symbols) -> list[clingo.Symbol]:
    """Symbols in a stable order (their text), independent of clingo's internal numbering."""
    return sorted(symbols, key=str)

"""Thin helpers over clingo: the shipped encodings, deterministic controls, symbols as text."""
from __future__ import annotations

import re
from functools import lru_cache
from importlib import resources

import clingo

from ..errors import ReasoningError

__all__ = ["ENCODINGS", "encoding", "new_control", "parse_symbol", "sort_symbols", "check_program",
           "HANDS", "hand_constant", "hand_name", "is_identifier", "ASP_IDENTIFIER"]

# The shipped encodings, in the order they are loaded.
ENCODINGS = ("time.lp", "thesis.lp", "commonsense.lp", "body.lp", "planning.lp")

# ASP constants for the robot's two hands, and the data model's names for them.
HANDS = {"left_hand": "LeftHand", "right_hand": "RightHand"}
_HAND_CONST = {v: k for k, v in HANDS.items()} | {"LH": "left_hand", "RH": "right_hand"}

ASP_IDENTIFIER = re.compile(r"[a-z][A-Za-z0-9_']*\Z")


def is_identifier(name: str) -> bool:
    """True for names clingo reads as a constant (lower-case first letter)."""
    return ASP_IDENTIFIER.match(name) is not None and name != "not"


def hand_constant(name: str) -> str | None:
    """``LeftHand``/``LH``/``left_hand`` -> ``left_hand``; None for a non-hand."""
    if name in HANDS:
        return name
    return _HAND_CONST.get(name)


def hand_name(constant: str) -> str:
    return HANDS[constant]


@lru_cache(maxsize=None)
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

"""The one error hierarchy of mirror: every error a user can cause is a ``MirrorError``.

Errors carry an optional location (source name, 1-based line and column) and, when the
offending text is known, render a caret under the bad character.
"""
from __future__ import annotations


class MirrorError(Exception):
    """Base class of every error mirror raises on bad input or a failed request."""

    def __init__(self, message: str, *, source: str | None = None, line: int | None = None,
                 column: int | None = None, text: str | None = None):
        self.message = message
        self.source = source
        self.line = line
        self.column = column
        self.text = text
        super().__init__(self._render())

    def location(self) -> str:
        """``file:line:column`` (the parts that are known), or an empty string."""
        parts = [p for p in (self.source, self.line, self.column) if p is not None]
        return ":".join(str(p) for p in parts)

    def _render(self) -> str:
        loc = self.location()
        head = f"{loc}: {self.message}" if loc else self.message
        if self.text is not None and self.line is not None and self.column is not None:
            lines = self.text.splitlines() or [""]
            if 1 <= self.line <= len(lines):
                src = lines[self.line - 1]
                head += f"\n  {src}\n  {' ' * (self.column - 1)}^"
        return head


class ParseError(MirrorError):
    """Text that does not follow its format's grammar."""


class ValidationError(MirrorError):
    """A well-formed value that breaks a rule of the data model (e.g. negative belief mass)."""


class LogicTypeError(MirrorError):
    """An ill-typed λ-term: names the subterm and both types."""


class NormalizationError(MirrorError):
    """β-normalisation exceeded its step or size bound (untyped, possibly divergent input)."""


class UnificationError(MirrorError):
    """A unification or matching problem outside the supported fragment."""


class LexiconError(MirrorError):
    """A malformed or inconsistent CCG lexicon or lexical entry."""


class CCGParseError(MirrorError):
    """A token sequence the CCG parser cannot handle (e.g. no lexical entry for a token)."""


class LearningError(MirrorError):
    """Bad training data or a learner configuration that cannot work."""


class MACFGError(MirrorError):
    """An observation the MACFG parser cannot apply (the forest is left unchanged)."""


class GrammarError(MirrorError):
    """A malformed or invalid MACFG grammar file."""


class ReasoningError(MirrorError):
    """An axiom, goal or episode the ASP reasoner cannot handle."""


class InconsistencyError(ReasoningError):
    """Observations and axioms contradict each other; ``explanation`` says how."""

    def __init__(self, message: str, explanation: list[str] | None = None, **kw):
        self.explanation = list(explanation or [])
        super().__init__(message, **kw)


class PlanningError(ReasoningError):
    """No plan within the given horizon or time limit, or an unplannable goal."""


class PluginError(MirrorError):
    """A plugin that cannot be found, loaded or run."""


class PerceptionError(MirrorError):
    """Unreadable video, wrong-shaped arrays and other bad perception input."""


class ExecutionError(MirrorError):
    """A plan an executor refuses as a whole (individual command failures go in the report)."""


class ResourceLimitError(MirrorError):
    """A documented resource bound (term size, sentence length, chart size, …) was exceeded."""


# ---------------------------------------------------------------------------- lark error words
# A lark parse error names the grammar's terminals (``__ANON_2``, ``_NL``, ``LPAR``, ``NAME``):
# internals of a ``*.lark`` file that mean nothing to the person who wrote the text. Readers turn
# them into the notation's own words with these two helpers.

def lark_terminal_words(name: str, parser=None, names: dict[str, str] | None = None) -> str:
    """What the lark terminal ``name`` stands for, in words: ``names[name]`` when given, the
    literal (quoted) for a string terminal of ``parser``, "end of line"/"end of input" for the
    newline and end terminals, else a lower-case description (never the terminal's own name)."""
    if names and name in names:
        return names[name]
    if name == "$END":
        return "end of input"
    term = None
    if parser is not None:
        term = next((t for t in getattr(parser, "terminals", ()) if t.name == name), None)
    pattern = getattr(term, "pattern", None)
    if pattern is not None and pattern.type == "str":
        return f"'{pattern.value}'"
    if name.lstrip("_") == "NL" or (pattern is not None and pattern.value in ("(\r?\n)+", "\r?\n", "\n")):
        return "end of line"
    if name.startswith("__ANON") or not name.strip("_"):
        return "another token"
    return "a " + name.strip("_").lower().replace("_", " ")


def lark_expected(expected, parser=None, names: dict[str, str] | None = None, limit: int = 8) -> str:
    """``expected one of ':', '@', end of line`` for a lark error's ``expected`` terminal names
    (in words, see ``lark_terminal_words``); an empty string when nothing is expected."""
    words = sorted({lark_terminal_words(n, parser, names) for n in expected or ()},
                   key=lambda w: (w.startswith(("a ", "an ", "end ", "another ")), w))
    if not words:
        return ""
    if len(words) > limit:
        words = words[:limit] + ["…"]
    return "expected " + (words[0] if len(words) == 1 else "one of " + ", ".join(words))


def lark_found(exc, text: str) -> str:
    """What a lark ``UnexpectedInput`` stopped at, in words: ``'x'``, ``character '{'``,
    ``end of line`` or ``end of input`` (never a terminal name)."""
    token = getattr(exc, "token", None)
    if token is not None:
        if token.type == "$END":
            return "end of input"
        if token.type.lstrip("_") == "NL" or not str(token).strip():
            return "end of line"
        return repr(str(token))
    pos = getattr(exc, "pos_in_stream", None)
    if isinstance(pos, int) and 0 <= pos < len(text):
        ch = text[pos]
        return "end of line" if ch in "\r\n" else f"character {ch!r}"
    return "end of input"


def lark_unexpected(exc, text: str, parser=None, names: dict[str, str] | None = None) -> str:
    """``unexpected ')'; expected a label`` for a lark ``UnexpectedInput`` (``lark_found`` and
    ``lark_expected`` of its ``expected`` terminals, when it has any)."""
    exp = lark_expected(getattr(exc, "expected", None), parser, names)
    return f"unexpected {lark_found(exc, text)}" + (f"; {exp}" if exp else "")

"""Derivations: immutable trees of rule applications, printed in the classic CCG layout
(categories under the words, a line of dashes with the rule under each step, the result and
its meaning centred below) or as an indented tree."""
from __future__ import annotations

from dataclasses import dataclass

from .category import Category

__all__ = ["Derivation", "layout", "tree"]


@dataclass(frozen=True)
class Derivation:
    """One derivation: ``rule`` (``lex`` for a word, a combinator name such as ``>`` or
    ``>T``, or a unary rule ``N=>NP``) giving ``category : semantics`` over ``span``."""
    rule: str
    category: Category
    semantics: object
    span: tuple[int, int]
    children: tuple["Derivation", ...] = ()
    word: str | None = None
    entry: object = None

    @property
    def words(self) -> tuple[str, ...]:
        if self.word is not None:
            return (self.word,)
        return tuple(w for c in self.children for w in c.words)

    def leaves(self) -> list["Derivation"]:
        if self.rule == "lex":
            return [self]
        return [leaf for c in self.children for leaf in c.leaves()]

    def steps(self) -> list["Derivation"]:
        """Non-leaf nodes, children before parents, left to right."""
        out: list = []
        for c in self.children:
            out.extend(c.steps())
        if self.rule != "lex":
            out.append(self)
        return out

    def label(self, semantics: bool = True) -> str:
        if semantics and self.semantics is not None:
            return f"{self.category} : {self.semantics}"
        return str(self.category)

    def __str__(self):
        return layout(self)

    def to_dict(self) -> dict:
        d = {"rule": self.rule, "category": str(self.category),
             "semantics": None if self.semantics is None else str(self.semantics),
             "span": list(self.span)}
        if self.word is not None:
            d["word"] = self.word
        if self.children:
            d["children"] = [c.to_dict() for c in self.children]
        return d


def layout(d: Derivation, semantics: bool = True) -> str:
    """The classic layout: words, lexical categories, then one dashed line per step."""
    leaves = d.leaves()
    widths = []
    for leaf in leaves:
        widths.append(max(len(leaf.word or ""), len(leaf.label(semantics))) + 2)
    starts = [0]
    for w in widths:
        starts.append(starts[-1] + w)

    def centred(text, lo, hi):
        pad = max(0, (hi - lo - len(text)) // 2)
        return " " * (lo + pad) + text

    lines = ["".join(_centre(leaf.word or "", w) for leaf, w in zip(leaves, widths)).rstrip(),
             "".join(_centre(leaf.label(semantics), w) for leaf, w in zip(leaves, widths)).rstrip()]
    for step in d.steps():
        lo, hi = starts[step.span[0]], starts[step.span[1]]
        lines.append(" " * lo + "-" * (hi - lo - 1) + step.rule)
        lines.append(centred(step.label(semantics), lo, hi))
    return "\n".join(line.rstrip() for line in lines)


def _centre(text: str, width: int) -> str:
    left = (width - len(text)) // 2
    return " " * left + text + " " * (width - len(text) - left)


def tree(d: Derivation, semantics: bool = True) -> str:
    """An indented tree, one node per line: ``category : semantics  (rule)``."""
    out: list[str] = []

    def walk(node: Derivation, prefix: str, last: bool, root: bool):
        tag = f"'{node.word}'" if node.rule == "lex" else node.rule
        head = "" if root else (prefix + ("└─ " if last else "├─ "))
        out.append(f"{head}{node.label(semantics)}  [{tag}]")
        child_prefix = "" if root else prefix + ("   " if last else "│  ")
        for i, c in enumerate(node.children):
            walk(c, child_prefix, i == len(node.children) - 1, False)

    walk(d, "", True, True)
    return "\n".join(out)

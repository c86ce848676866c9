"""The one tree type of both MACFG parsers, and forests of them.

Penn-treebank brackets (``(HP (H LeftHand) (AP (A Grasp1) (O Knife)))``, ids as ``HP.1``), JSON,
a text drawing, Graphviz DOT and networkx. Trees are immutable; leaves are plain strings.
"""
from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from typing import Iterator, Union

from lark import Lark
from lark.exceptions import UnexpectedInput

from ..errors import ParseError, lark_unexpected

__all__ = ["Tree", "Forest", "parse_tree", "parse_forest", "DUMMY"]

DUMMY = "DUMMY"
_ID_LABEL = re.compile(r"^(.+)\.(\d+)$")
Child = Union["Tree", str]
_new, _set = object.__new__, object.__setattr__


@dataclass(frozen=True, slots=True)
class Tree:
    """A labelled node: ``label``, ordered ``children`` (trees or leaf words) and an optional ``id``."""
    label: str
    children: tuple[Child, ...] = ()
    id: int | None = None
    _words: frozenset | None = field(default=None, init=False, repr=False, compare=False, hash=False)
    _penn: str | None = field(default=None, init=False, repr=False, compare=False, hash=False)

    @classmethod
    def make(cls, label: str, children: tuple[Child, ...], id: int | None = None, *,
             penn: str | None = None) -> "Tree":
        """The same as ``Tree(label, children, id)`` for trusted arguments, without the dataclass
        overhead; ``penn``: its Penn brackets without ids, when the caller made them already."""
        t = _new(cls)
        if cls is Tree:   # the slots' own descriptors (no attribute lookup per field)
            _LABEL(t, label)
            _CHILDREN(t, children)
            _ID(t, id)
            _WORDS(t, None)
            _PENN(t, penn)
            return t
        _set(t, "label", label)
        _set(t, "children", children)
        _set(t, "id", id)
        _set(t, "_words", None)
        _set(t, "_penn", penn)
        return t

    # ------------------------------------------------------------------ structure
    @property
    def is_preterminal(self) -> bool:
        return len(self.children) == 1 and isinstance(self.children[0], str)

    @property
    def words(self) -> frozenset[str]:
        """Every leaf word below this node (computed once)."""
        words = self._words
        if words is None:
            kids = self.children
            if len(kids) == 1 and type(kids[0]) is str:
                words = frozenset(kids)
            elif len(kids) == 2 and type(kids[0]) is Tree and type(kids[1]) is Tree:  # the common case
                words = (kids[0]._words or kids[0].words) | (kids[1]._words or kids[1].words)
            else:
                words = frozenset().union(*(c.words if isinstance(c, Tree) else (c,) for c in kids))
            object.__setattr__(self, "_words", words)
        return words

    def leaves(self) -> list[str]:
        """Leaf words, left to right."""
        out: list[str] = []
        for c in self.children:
            out.extend([c] if isinstance(c, str) else c.leaves())
        return out

    def subtrees(self) -> Iterator["Tree"]:
        """This node and every node below it, pre-order."""
        yield self
        for c in self.children:
            if isinstance(c, Tree):
                yield from c.subtrees()

    def productions(self) -> list[tuple[str, tuple[str, ...]]]:
        """``(label, child labels or words)`` of every node, pre-order."""
        return [(t.label, tuple(c if isinstance(c, str) else c.label for c in t.children)) for t in self.subtrees()]

    def strip_ids(self) -> "Tree":
        return Tree(self.label, tuple(c if isinstance(c, str) else c.strip_ids() for c in self.children))

    def height(self) -> int:
        return 1 + max((c.height() if isinstance(c, Tree) else 0 for c in self.children), default=0)

    # ------------------------------------------------------------------ Penn brackets
    def to_penn(self, ids: bool = False) -> str:
        """Penn brackets; without ids computed once per node (the on-line parser's forests share
        their unchanged trees from step to step, so each step prints only what is new)."""
        if not ids:
            penn = self._penn
            if penn is None:
                kids = self.children
                penn = (f"({self.label} " + " ".join(c if type(c) is str else c._penn or c.to_penn() for c in kids) + ")"
                        if kids else f"({self.label})")
                object.__setattr__(self, "_penn", penn)
            return penn
        head = f"{self.label}.{self.id}" if self.id is not None else self.label
        if not self.children:
            return f"({head})"
        return f"({head} " + " ".join(c if isinstance(c, str) else c.to_penn(ids) for c in self.children) + ")"

    def __str__(self) -> str:
        return self.to_penn()

    @classmethod
    def parse(cls, text: str, source: str = "<tree>") -> "Tree":
        return parse_tree(text, source)

    # ------------------------------------------------------------------ JSON
    def to_json(self) -> dict:
        out: dict = {"label": self.label}
        if self.id is not None:
            out["id"] = self.id
        out["children"] = [c if isinstance(c, str) else c.to_json() for c in self.children]
        return out

    @classmethod
    def from_json(cls, data: dict | str) -> "Tree":
        if isinstance(data, str):
            try:
                data = json.loads(data)
            except json.JSONDecodeError as exc:
                raise ParseError(f"not valid JSON: {exc.msg}", line=exc.lineno, column=exc.colno) from None
        if not isinstance(data, dict) or not isinstance(data.get("label"), str):
            raise ParseError("a tree's JSON form is an object with a 'label' string and 'children'")
        kids = data.get("children", [])
        if not isinstance(kids, list):
            raise ParseError(f"'children' of {data['label']!r} must be a list")
        node_id = data.get("id")
        if node_id is not None and not isinstance(node_id, int):
            raise ParseError(f"'id' of {data['label']!r} must be an integer")
        return cls(data["label"], tuple(c if isinstance(c, str) else cls.from_json(c) for c in kids), node_id)

    # ------------------------------------------------------------------ drawings and graphs
    def draw(self, ids: bool = False) -> str:
        """A text drawing, one node per line, with box-drawing branches."""
        lines: list[str] = []

        def name(t: Tree) -> str:
            head = f"{t.label}.{t.id}" if ids and t.id is not None else t.label
            return f"{head} {t.children[0]}" if t.is_preterminal else head

        def walk(t: Child, prefix: str, last: bool, root: bool) -> None:
            text = t if isinstance(t, str) else name(t)
            lines.append(text if root else prefix + ("└── " if last else "├── ") + text)
            if isinstance(t, Tree) and not t.is_preterminal:
                inner = "" if root else prefix + ("    " if last else "│   ")
                for i, c in enumerate(t.children):
                    walk(c, inner, i == len(t.children) - 1, False)

        walk(self, "", True, True)
        return "\n".join(lines)

    def to_networkx(self):
        """A ``networkx.DiGraph``: node attributes ``label``, ``id`` and ``word`` (leaves); edges parent → child."""
        import networkx as nx
        g = nx.DiGraph()
        _add_nodes(g, self, [0], None)
        return g

    def to_dot(self, ids: bool = False, name: str = "tree") -> str:
        return _dot([self], ids, name)


def _add_nodes(g, t: Child, counter: list[int], parent) -> None:
    key = counter[0]
    counter[0] += 1
    if isinstance(t, str):
        g.add_node(key, label=t, word=t, id=None)
    else:
        g.add_node(key, label=t.label, id=t.id, word=None)
        for c in t.children:
            _add_nodes(g, c, counter, key)
    if parent is not None:
        g.add_edge(parent, key)


def _dot(trees, ids: bool, name: str) -> str:
    out = [f"digraph {name} {{", "  node [shape=plaintext, fontname=Helvetica];"]
    counter = [0]

    def esc(s: str) -> str:
        return s.replace("\\", "\\\\").replace('"', '\\"')

    def walk(t: Child) -> str:
        key = f"n{counter[0]}"
        counter[0] += 1
        if isinstance(t, str):
            out.append(f'  {key} [label="{esc(t)}", fontcolor=blue];')
            return key
        head = f"{t.label}.{t.id}" if ids and t.id is not None else t.label
        out.append(f'  {key} [label="{esc(head)}"];')
        for c in t.children:
            out.append(f"  {key} -> {walk(c)};")
        return key

    for t in trees:
        walk(t)
    out.append("}")
    return "\n".join(out) + "\n"



_LABEL, _CHILDREN, _ID = Tree.label.__set__, Tree.children.__set__, Tree.id.__set__
_WORDS, _PENN = Tree._words.__set__, Tree._penn.__set__

@dataclass(frozen=True, slots=True)
class Forest:
    """The on-line parser's state: an ordered tuple of trees (shown under a ``DUMMY`` root)."""
    trees: tuple[Tree, ...] = ()

    def __iter__(self) -> Iterator[Tree]:
        return iter(self.trees)

    def __len__(self) -> int:
        return len(self.trees)

    def __getitem__(self, i: int) -> Tree:
        return self.trees[i]

    def find(self, word: str) -> int | None:
        """Index of the tree holding ``word`` (the highest subtree containing it), or None."""
        for i, t in enumerate(self.trees):
            if word in (t._words or t.words):
                return i
        return None

    def words(self) -> frozenset[str]:
        return frozenset().union(*(t.words for t in self.trees))

    def to_penn(self, ids: bool = False, dummy: bool = False) -> str:
        body = " ".join([t._penn or t.to_penn() for t in self.trees] if not ids else [t.to_penn(ids) for t in self.trees])
        if dummy:
            return f"({DUMMY} {body})" if body else f"({DUMMY})"
        return body

    def __str__(self) -> str:
        return self.to_penn()

    def as_tree(self) -> Tree:
        return Tree(DUMMY, self.trees)

    def to_json(self) -> list[dict]:
        return [t.to_json() for t in self.trees]

    @classmethod
    def from_json(cls, data) -> "Forest":
        if isinstance(data, str):
            try:
                data = json.loads(data)
            except json.JSONDecodeError as exc:
                raise ParseError(f"not valid JSON: {exc.msg}", line=exc.lineno, column=exc.colno) from None
        if not isinstance(data, list):
            raise ParseError("a forest's JSON form is a list of trees")
        return cls(tuple(Tree.from_json(t) for t in data))

    def draw(self, ids: bool = False) -> str:
        return self.as_tree().draw(ids)

    def to_dot(self, ids: bool = False, name: str = "forest") -> str:
        return _dot(self.trees, ids, name)

    def to_networkx(self):
        """One ``networkx.DiGraph`` holding every tree (weakly connected components = trees)."""
        import networkx as nx
        g = nx.DiGraph()
        counter = [0]
        for t in self.trees:
            _add_nodes(g, t, counter, None)
        return g

    @classmethod
    def parse(cls, text: str, source: str = "<forest>") -> "Forest":
        return parse_forest(text, source)


@lru_cache(maxsize=1)
def _penn() -> Lark:
    text = resources.files(__package__).joinpath("penn.lark").read_text(encoding="utf-8")
    return Lark(text, parser="lalr")


def _build(node) -> Tree:
    head = str(node.children[0])
    m = _ID_LABEL.match(head)
    label, node_id = (m.group(1), int(m.group(2))) if m else (head, None)
    kids = tuple(str(c.children[0]) if c.data == "word" else _build(c) for c in node.children[1:])
    return Tree(label, kids, node_id)


def _bad_tree(exc, text: str, source: str) -> ParseError:
    """``bad bracketed tree: unexpected ')'; expected a label`` (no grammar terminal names)."""
    msg = "bad bracketed tree: " + lark_unexpected(exc, text, _penn(), {"SYMBOL": "a label or a word"})
    return ParseError(msg, source=source, line=exc.line if exc.line and exc.line > 0 else None,
                      column=exc.column if exc.column and exc.column > 0 else None, text=text)


def parse_forest(text: str, source: str = "<forest>") -> Forest:
    """Bracketed trees separated by spaces; a single ``(DUMMY ...)`` is unwrapped."""
    try:
        parsed = _penn().parse(text)
    except UnexpectedInput as exc:
        raise _bad_tree(exc, text, source) from None
    trees = tuple(_build(t) for t in parsed.children)
    if len(trees) == 1 and trees[0].label == DUMMY:
        if any(isinstance(c, str) for c in trees[0].children):
            raise ParseError("DUMMY holds trees, not words", source=source)
        trees = trees[0].children
    return Forest(trees)


def parse_tree(text: str, source: str = "<tree>") -> Tree:
    """Exactly one bracketed tree."""
    try:
        parsed = _penn().parse(text)
    except UnexpectedInput as exc:
        raise _bad_tree(exc, text, source) from None
    if len(parsed.children) != 1:
        raise ParseError(f"expected one tree, found {len(parsed.children)}", source=source)
    return _build(parsed.children[0])

"""A lean driver for a lark-generated LALR(1) table.

lark builds the lexer terminals and the parse table from ``syntax.lark``; this module runs that
table in one tight loop (a single compiled regex for the tokens, unit reductions that only move
the state) instead of lark's general per-token machinery. It builds exactly what lark's inline
transformer would; on any error it returns ``None`` so that the caller re-parses with lark
itself for lark's precise error report.
"""
from __future__ import annotations

import re

from lark import Lark
from lark.lexer import PatternStr

_PASS, _CALL, _SPLICE = range(3)


class _Splice(list):
    """Children of an inlined (``_name``) rule, spliced into the parent's children."""


def _literals(regex: str) -> list[str]:
    """The literal alternatives of a lark string-terminal regex such as ``(?:\\->|=>|→)``."""
    body = regex[3:-1] if regex.startswith("(?:") and regex.endswith(")") else regex
    out, cur, i = [], [], 0
    while i < len(body):
        ch = body[i]
        if ch == "\\" and i + 1 < len(body):
            cur.append(body[i + 1])
            i += 2
            continue
        if ch == "|":
            out.append("".join(cur))
            cur = []
        else:
            cur.append(ch)
        i += 1
    out.append("".join(cur))
    return out


class FastLALR:
    """Parse with ``lark_parser``'s own LALR table and terminals; ``builders`` maps rule names
    and aliases to functions of the kept children (as lark's ``v_args(inline=True)``)."""

    def __init__(self, lark_parser: Lark, builders: dict):
        frontend = lark_parser.parser
        table = frontend.parser.parser.parse_table
        (self.start,) = table.start_states.values()
        (self.end,) = table.end_states.values()
        self._lexer(lark_parser)
        goto: dict = {}
        action: dict = {}
        for state, acts in table.states.items():
            action[state] = row = {}
            for sym, (act, arg) in acts.items():
                sym = str(sym)  # plain str keys: lark's Token compares slowly
                if act.name == "Shift":
                    if sym.isupper() or sym == "$END":
                        row[sym] = (True, arg)
                    else:
                        goto[(state, sym)] = arg
                else:
                    row[sym] = (False, self._reducer(arg, builders))
        self.action = action
        self.goto = goto
        self._units: dict = {}

    def _lexer(self, lark_parser: Lark) -> None:
        name_def = None
        ignore = set(lark_parser.ignore_tokens)
        parts, keywords, ws = [], {}, []
        terms = list(lark_parser.terminals)
        for t in terms:
            if t.name == "NAME":
                name_def = t
        name_re = re.compile(name_def.pattern.to_regexp())
        ops = []
        for t in terms:
            if t.name == "NAME":
                continue
            if t.name in ignore:
                ws.append(t.pattern.to_regexp())
                continue
            if isinstance(t.pattern, PatternStr) and name_re.fullmatch(t.pattern.value):
                keywords[t.pattern.value] = t.name
                continue
            ops.append(t)
        ops.sort(key=lambda t: (-t.pattern.max_width, -len(t.pattern.value), t.name))
        # every operator terminal is a set of literal strings; find them by matching the
        # terminal's own regex against the characters and strings the grammar mentions
        self.ops: dict[str, str] = {}
        for t in ops:
            rx = re.compile(t.pattern.to_regexp())
            for lit in _literals(t.pattern.to_regexp()):
                if rx.fullmatch(lit):
                    self.ops.setdefault(lit, t.name)
        alts = "|".join(f"(?:{t.pattern.to_regexp()})" for t in ops)
        # one optional run of ignored text before each token (each ignore terminal is itself a
        # repetition, so ``?`` suffices and nothing can backtrack badly)
        space = f"(?:{'|'.join(ws)})?" if len(ws) == 1 else f"(?:{'|'.join(ws)})*"
        # the token group is optional, so trailing ignored text ends in one empty match instead
        # of backtracking; ``.`` catches any other character (then lark reports it)
        self.token_re = re.compile(f"{space}({alts}|{name_def.pattern.to_regexp()}|.)?", re.S)
        self.name_re = name_re
        self.keywords = keywords

    def _reducer(self, rule, builders):
        n = len(rule.expansion)
        kept = tuple(i for i, sym in enumerate(rule.expansion)
                     if not (sym.is_term and sym.filter_out))
        splices = any(not sym.is_term and sym.name.startswith("_") for sym in rule.expansion)
        origin = str(rule.origin.name)
        if origin.startswith("_"):
            return (n, origin, _SPLICE, None, kept, splices)
        if rule.alias is None and rule.options.expand1:
            if len(kept) != 1 or splices:
                raise ValueError(f"rule {origin} does not inline to one child")
            return (n, origin, _PASS, None, kept, False)
        fn = builders.get(rule.alias or origin)
        if fn is None:
            raise ValueError(f"no builder for rule {rule.alias or origin}")
        return (n, origin, _CALL, fn, kept, splices)

    def parse(self, text: str):
        action, goto = self.action, self.goto
        keywords = self.keywords
        states = [self.start]
        values: list = []
        push_state, push_value = states.append, values.append
        reduce = self._reduce
        units = self._units
        ops = self.ops
        name_match = self.name_re.fullmatch
        for tok in self.token_re.findall(text):
            if not tok:
                continue
            ttype = ops.get(tok)
            if ttype is None:
                if not name_match(tok):
                    return None  # a character no terminal accepts
                ttype = keywords.get(tok, "NAME")
                value = tok
            else:
                value = None
            while True:
                act = action[states[-1]].get(ttype)
                if act is None:
                    return None
                if act[0]:
                    push_state(act[1])
                    push_value(value)
                    break
                red = act[1]
                if red[2] == _PASS and red[0] == 1:
                    # a chain of unit rules only moves the top state, as a function of
                    # (state below, top state, lookahead): computed once, then looked up
                    key = (states[-2], states[-1], ttype)
                    top = units.get(key)
                    if top is None:
                        below, top = states[-2], states[-1]
                        while True:
                            a = action[top].get(ttype)
                            if a is None or a[0] or a[1][2] != _PASS or a[1][0] != 1:
                                break
                            top = goto[(below, a[1][1])]
                        units[key] = top
                    states[-1] = top
                elif red[2] == _CALL and not red[5]:  # the common case, inline
                    n = red[0]
                    vals = values[-n:]
                    del values[-n:]
                    del states[-n:]
                    kept = red[4]
                    if len(kept) == 1:
                        value = red[3](vals[kept[0]])
                    elif len(kept) == 2:
                        value = red[3](vals[kept[0]], vals[kept[1]])
                    else:
                        value = red[3](*[vals[i] for i in kept])
                    push_state(goto[(states[-1], red[1])])
                    push_value(value)
                else:
                    reduce(red, states, values, goto)
        end = self.end
        while True:
            act = action[states[-1]].get("$END")
            if act is None or act[0]:
                return None
            reduce(act[1], states, values, goto)
            if states[-1] == end:
                return values[-1]

    @staticmethod
    def _reduce(red, states, values, goto):
        n, origin, kind, fn, kept, splices = red
        if kind == _PASS and n == 1:
            states[-1] = goto[(states[-2], origin)]
            return
        if n:
            vals = values[-n:]
            del values[-n:]
            del states[-n:]
        else:
            vals = []
        if splices:
            first = vals[kept[0]] if kept else None
            if kind == _SPLICE and type(first) is _Splice:
                children = first  # a left-recursive list rule: extend in place, O(1) a step
                kept = kept[1:]
            else:
                children = []
            for i in kept:
                v = vals[i]
                if type(v) is _Splice:
                    children.extend(v)
                else:
                    children.append(v)
        else:
            children = [vals[i] for i in kept]
        if kind == _CALL:
            value = fn(*children)
        elif kind == _SPLICE:
            value = children if type(children) is _Splice else _Splice(children)
        else:
            value = children[0]
        states.append(goto[(states[-1], origin)])
        values.append(value)

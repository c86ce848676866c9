"""A hand-written reader for the λ-term notation: operator precedence over an explicit stack.

``syntax.lark`` (nltk scope) and ``syntax_wide.lark`` (wide scope) are the specification; this
reader accepts exactly the texts they accept and builds exactly the terms their rules build (the
same builders, ``parser._BUILDERS``), without lark's per-token machinery: one C-level regex pass
splits the text (what lies between its matches must be empty), one loop over the tokens builds
the term (a run of one operator over names and predications of names in an inner loop). Nothing
recurses, whatever the nesting depth. It reports no errors itself: ``read`` returns ``None`` for a text the grammar
rejects, and ``parser.parse`` then asks lark's parser, which finds and describes the error (so an
error says the same words at the same place as before). ``tests/logic/test_reader_differential.py``
checks the two readers against each other.

The grammar as precedence levels (loosest first)::

    1 <->   2 ->   3 |   4 &   5 = !=   (all binary, left-associative)
    6 application  f(a, b)  (postfix, after any primary)
    7 primary: NAME, NAME(args) (binds before any prefix operator), (expr), -primary, binders

A prefix operator takes a body that extends while the operators met are at least its level:
``-`` always a primary (7); under nltk scope ``\\x.`` a primary (7) and a quantifier an equality
(5); under wide scope every binder's body extends as far right as possible (1).
"""
from __future__ import annotations

import re

from ..errors import ParseError
from .terms import (
    RESERVED,
    SHARED_MIN_SIZE,
    VARIABLE_NAME,
    All,
    And,
    App,
    Const,
    Eq,
    Exists,
    Iff,
    Imp,
    Lam,
    Or,
    Term,
    Var,
    _AppM,
    _BinaryM,
    _BinderM,
    mk_app,
    mk_binary,
    mk_binder,
    mk_leaf,
    mk_not,
)

__all__ = ["name_leaf", "read"]

_AND_TAG = And._tag

_WS = r"[ \t\f\r\n]*"   # lark's common.WS
_NAME = r"[A-Za-z0-9_?@][A-Za-z0-9_?@']*"
# longest match first, as lark's lexer: '<->' before '->' before '-', '!=' before '!', '=>' before '='
_OPS = r"<->|<=>|->|=>|!=|[()&|,.=\-!^\\λ¬∧∨→↔≠∀∃]"
# a predication of names, ``f(x, y)``, is one token (the commonest shape): a name, then
# optionally its list of names (the names possessive: what may follow one is no name character)
_PNAME = r"[A-Za-z0-9_?@][A-Za-z0-9_?@']*+"
_PWS = _WS + "+"   # possessive: white space is never given back
_FLAT_ARGS = rf"\({_PWS}{_PNAME}{_PWS}(?:,{_PWS}{_PNAME}{_PWS})*\)"
# a name and the '(' after it, ``f(``, are one token too where the arguments are no flat list
# and a run of predications of names joined by '&', ``p(x) & q(x) & r(x)``, is one token (split
# by str.split: the commonest shape of a meaning's body)
# A run of white space no token follows (at the end, or before a character no token matches) is
# one match of its own (an empty token, dropped): else findall would try it again from each of its
# characters, a quadratic scan ('x' and 40,000 spaces took 46 s).
# A chain of two or more unary predications with the ')' after it, ``f(g(h(x)))`` or ``F(F(x)))`` (no white
# space inside), is one token too: its names split by '(', then its ')'s, which may close more
# than it opened (the surplus closes what is open before it) or fewer (the heads left open wait
# for their other arguments, as after ``f(``). A run of ')' is one token (up to 32: each run is a
# key of _KIND).
_NEST = rf"(?:\({_PNAME}){{2,}}\)++"
# A λ and its variables up to the '.', ``\x y.``, are one token as well (every lexical meaning
# starts so): the names split by white space, the '.' last.
_LAMBDA_HEAD = rf"[\\λ]{_PWS}{_PNAME}(?:[ \t\f\r\n]++{_PNAME})*{_PWS}\."
_TOKENS = re.compile(f"{_PWS}({_LAMBDA_HEAD}|{_PNAME}(?:{_FLAT_ARGS}(?:{_PWS}&{_PWS}{_PNAME}{_FLAT_ARGS})+|{_NEST}|{_FLAT_ARGS}"
                     f"|{_PWS}\\()?|\\){{1,32}}|{_OPS})"
                     r"|[ \t\f\r\n]++")


# token kinds
(_K_LPAR, _K_RPAR, _K_COMMA, _K_DOT, _K_NOT, _K_LAMBDA, _K_ALL, _K_EXISTS, _K_BIN) = range(9)


_LEAVES: dict[str, Term] = {}


def name_leaf(tok):
    """The leaf for a lexed name (shared: terms are immutable); the parser's ``name`` builder."""
    leaf = _LEAVES.get(tok)
    if leaf is None:
        s = str(tok)
        if s in RESERVED:  # lark's lexer never yields these as NAME; kept for safety
            raise ParseError(f"{s!r} is a reserved word")
        leaf = mk_leaf(Var if VARIABLE_NAME.match(s) else Const, s)
        if len(_LEAVES) > 100_000:
            _LEAVES.clear()
        _LEAVES[s] = leaf
    return leaf


_BIN = {}   # token -> (level, class); '!=' is (5, None): Not(Eq(a, b))
for _toks, _level, _cls in (
        (("<->", "<=>", "↔"), 1, Iff),
        (("->", "=>", "→"), 2, Imp),
        (("|", "∨"), 3, Or),
        (("&", "^", "∧"), 4, And),
        (("=",), 5, Eq),
        (("!=", "≠"), 5, None)):
    for _t in _toks:
        _BIN[_t] = (_level, _cls)


def _flat(tok, flats):
    """The term of a flat predication token ``f(x, y)``, remembered in ``flats``; ``None`` when a
    keyword stands where a name belongs. Only terms under ``SHARED_MIN_SIZE`` nodes are shared:
    the same text may stand under different binders (``\\x.f(x) & \\x.f(x)``), and type inference
    remembers a large subterm's type by identity."""
    head, _, rest = tok[:-1].partition("(")
    if "," not in rest:   # one argument (the commonest)
        rest = rest.strip()
        if head in _KIND or rest in _KIND:
            return None
        fn = flats[tok] = mk_app(_LEAVES.get(head) or name_leaf(head), _LEAVES.get(rest) or name_leaf(rest))
        return fn
    fn = None
    for name in (head, *rest.split(",")):
        name = name.strip()
        if name in _KIND:
            return None
        a = _LEAVES.get(name) or name_leaf(name)
        fn = a if fn is None else mk_app(fn, a)
    if fn._size < SHARED_MIN_SIZE:
        flats[tok] = fn
    return fn


def _binary(cls, a, b):
    return mk_binary(cls, a, b) if cls is not None else mk_not(mk_binary(Eq, a, b))


_KIND = {"(": _K_LPAR, ")": _K_RPAR, ",": _K_COMMA, ".": _K_DOT,
         "-": _K_NOT, "!": _K_NOT, "¬": _K_NOT, "\\": _K_LAMBDA, "λ": _K_LAMBDA,
         "all": _K_ALL, "forall": _K_ALL, "∀": _K_ALL,
         "exists": _K_EXISTS, "exist": _K_EXISTS, "some": _K_EXISTS, "∃": _K_EXISTS}
for _t in _BIN:
    _KIND[_t] = _K_BIN
for _k in range(2, 33):
    _KIND[")" * _k] = _K_RPAR

# operator-stack entries: (tag, level, payload, names); a prefix entry's payload is None for '-'
# or the binder's class, its names the binder's variables (leaves)
_T_BIN, _T_PRE, _T_GROUP, _T_CALL = range(4)
_APP_LEVEL = 6


def _bind(cls, names, body, deferred):
    """A binder of constant-like names (``deferred`` notes that the term needs its renaming pass)."""
    for name in reversed(names):
        body = mk_binder(cls, name_leaf(name) if VARIABLE_NAME.match(name) else mk_leaf(Var, name), body)
    deferred.append(True)
    return body


def _prefix(entry, body, deferred):
    cls = entry[2]
    if cls is None:
        return mk_not(body)
    leaves = entry[3]
    for v in leaves:
        if type(v) is not Var:
            return _bind(cls, [v.name for v in leaves], body, deferred)   # a constant-like name bound
    tag = cls._tag
    for v in reversed(leaves):
        t = _BinderM()   # mk_binder(cls, v, body), inlined
        t.var = v
        t.body = body
        t._hash = hash((tag, v._hash, body._hash))
        t._size = 1 + body._size
        t.__class__ = cls
        body = t
    return body


def _reduce(level, ops, values, deferred):
    """Pop the operators that bind tighter than an operator of ``level`` arriving."""
    while ops:
        top = ops[-1]
        tag = top[0]
        if tag == _T_BIN:
            if top[1] < level:
                return
            ops.pop()
            right = values.pop()
            values[-1] = _binary(top[2], values[-1], right)
        elif tag == _T_PRE:
            if top[1] <= level:
                return
            ops.pop()
            values[-1] = _prefix(top, values[-1], deferred)
        else:
            return


def _close(count, ops, values, deferred):
    """``count`` ')'s: each reduces down to the innermost '(' and closes it (a call's last
    argument joins it). False when one has no '(' to close."""
    for _ in range(count):
        while ops:                          # reduce down to the innermost '('
            top = ops.pop()
            tag = top[0]
            if tag == _T_BIN:
                right = values.pop()
                values[-1] = _binary(top[2], values[-1], right)
            elif tag == _T_PRE:
                leaves = top[3]
                if leaves is not None and len(leaves) == 1 and type(leaves[0]) is Var:
                    values[-1] = mk_binder(top[2], leaves[0], values[-1])   # \x. (the commonest)
                else:
                    values[-1] = _prefix(top, values[-1], deferred)
            else:
                break
        else:
            return False
        if tag == _T_CALL:
            fn = top[2]
            for a in top[3]:
                fn = mk_app(fn, a)
            values[-1] = mk_app(fn, values[-1])
        # a group closes: its value stays
    return True


def read(text: str, wide: bool = False):
    """The term ``text`` denotes under the grammar (``wide``: syntax_wide.lark), or ``None`` when
    the grammar rejects the text (the caller asks lark why)."""
    # split: the tokens at the odd places (None for a match of white space alone), at the even
    # places what lies between two matches; the tokens cover every character but white space, or
    # lark's lexer fails on one, and white space between tokens is inside a match: so anything
    # between two matches is a character no token covers
    parts = _TOKENS.split(text)
    if "".join(parts[::2]):
        return None
    toks = parts[1::2]
    if None in toks:
        toks = [t for t in toks if t is not None]
    deferred = []   # a binder bound a constant-like name: one renaming pass at the end
    kind_of = _KIND.get
    leaf = _LEAVES.get
    AppM, BinM = _AppM, _BinaryM   # the mutable twins (terms.mk_app)
    flats: dict = {}   # the predications of names read so far (terms are immutable: shared)
    binder_level = 1 if wide else 7
    quant_level = 1 if wide else 5
    values: list = []
    ops: list = []
    vpush, vpop, opush = values.append, values.pop, ops.append
    operand = True          # expecting an operand (else an operator, ')' ',' or the end)
    prev_name = False       # the last token was a bare NAME operand (so '(' makes a pred)
    i, n = 0, len(toks)

    while i < n:
        tok = toks[i]
        i += 1
        kind = kind_of(tok)
        if operand:
            if kind is None:                    # a name, or a flat predication
                last = tok[-1]
                if last == ")":
                    fn = flats.get(tok)
                    if fn is not None:          # a predication of names read before
                        vpush(fn)
                        prev_name = operand = False
                        continue
                    if "&" in tok:              # a run p(x) & q(x) & …, as its tokens one by one
                        parts = tok.split("&")
                        for k, part in enumerate(parts):
                            part = part.strip()
                            fn = flats.get(part) or _flat(part, flats)
                            if fn is None:
                                return None     # a keyword is no name
                            if k == 0:          # the first operand, then the first '&'
                                vpush(fn)
                                top = ops[-1] if ops else None
                                if top is not None and top[0] == _T_BIN and top[1] == 4:
                                    right = vpop()
                                    values[-1] = mk_binary(top[2], values[-1], right)   # level 4: And
                                else:
                                    _reduce(4, ops, values, deferred)
                                    opush((_T_BIN, 4, And, None))
                            elif k < len(parts) - 1:    # whole: the same operator follows it
                                left = values[-1]   # mk_binary(And, left, fn), inlined
                                t = BinM()
                                t.left = left
                                t.right = fn
                                t._hash = hash((_AND_TAG, left._hash, fn._hash))
                                t._size = 1 + left._size + fn._size
                                t.__class__ = And
                                values[-1] = t
                            else:               # the last: an operand, as any other
                                vpush(fn)
                    elif len(parts := tok.split("(")) > 2:    # a chain f(g(x))), its ')'s
                        name = parts.pop()
                        closes = len(name)
                        name = name.rstrip(")")
                        closes -= len(name)
                        if name in RESERVED or not RESERVED.isdisjoint(parts):
                            return None         # a keyword is no name
                        opens = len(parts)
                        if closes >= opens:     # the chain closed in the token: shared as a flat one
                            whole = tok[:len(tok) - closes + opens] if closes > opens else tok
                            fn = flats.get(whole)
                            shut = 0
                        else:
                            fn = None
                            shut = opens - closes   # heads left open
                            for k in range(shut):   # outermost first, as f( would push them
                                opush((_T_CALL, 0, leaf(parts[k]) or name_leaf(parts[k]), []))
                        if fn is None:
                            key = parts[-1] + "(" + name + ")"   # the innermost, shared as a flat one
                            fn = flats.get(key) or _flat(key, flats)
                            for k in range(opens - 2, shut - 1, -1):
                                h = leaf(parts[k]) or name_leaf(parts[k])
                                t = AppM()        # mk_app(h, fn), inlined
                                t.fn = h
                                t.arg = fn
                                t._hash = hash((3, h._hash, fn._hash))
                                t._size = 1 + h._size + fn._size
                                t.__class__ = App
                                fn = t
                            if not shut and fn._size < SHARED_MIN_SIZE:
                                flats[whole] = fn
                        vpush(fn)
                        operand = prev_name = False
                        if closes > opens and not _close(closes - opens, ops, values, deferred):
                            return None         # unbalanced ')'
                        continue
                    else:
                        fn = _flat(tok, flats)
                        if fn is None:
                            return None         # a keyword is no name
                        vpush(fn)
                    prev_name = False
                elif last == "(":               # f( : a predication's arguments follow
                    name = tok[:-1].rstrip()
                    if name in _KIND:
                        return None             # a keyword is no name
                    opush((_T_CALL, 0, leaf(name) or name_leaf(name), []))
                    continue                    # an operand follows
                elif last == ".":               # \x y. : a λ and its variables
                    names = tok[1:-1].split()
                    if not RESERVED.isdisjoint(names):
                        return None             # a keyword is no variable
                    opush((_T_PRE, binder_level, Lam, [leaf(v) or name_leaf(v) for v in names]))
                    continue                    # its body follows
                else:
                    vpush(leaf(tok) or name_leaf(tok))
                    prev_name = True
                operand = False
            elif kind == _K_LPAR:
                opush((_T_GROUP, 0, None, None))
            elif kind == _K_NOT:
                opush((_T_PRE, 7, None, None))
            elif kind == _K_LAMBDA or kind == _K_ALL or kind == _K_EXISTS:
                leaves = []
                while i < n and kind_of(toks[i]) is None:
                    name = toks[i]
                    if name[-1] in ")(":
                        return None             # a predication where a variable belongs
                    leaves.append(leaf(name) or name_leaf(name))
                    i += 1
                if not leaves or i >= n or toks[i] != ".":
                    return None
                i += 1
                if kind == _K_LAMBDA:
                    opush((_T_PRE, binder_level, Lam, leaves))
                else:
                    opush((_T_PRE, quant_level, All if kind == _K_ALL else Exists, leaves))
            else:
                return None
            continue
        # an operator position
        prev, prev_name = prev_name, False
        if kind == _K_BIN:
            level, cls = _BIN[tok]
            top = ops[-1] if ops else None
            if top is not None and top[0] == _T_BIN and top[1] == level:
                # a chain of one level (a & b & c ...): below the top, by the invariant of the
                # stack, nothing binds tighter than this level, so one reduction is all
                right = vpop()
                prev_cls = top[2]
                if prev_cls is not None:
                    values[-1] = mk_binary(prev_cls, values[-1], right)
                else:
                    values[-1] = mk_not(mk_binary(Eq, values[-1], right))
                if prev_cls is not cls:
                    ops[-1] = (_T_BIN, level, cls, None)
            else:
                _reduce(level, ops, values, deferred)
                opush((_T_BIN, level, cls, None))
            operand = True
            if cls is not None and i + 1 < n and toks[i + 1] == tok:
                tag = cls._tag
                # a run "op a op b op …" of this operator over names and predications of names:
                # each operand is whole (the same operator follows it), so it joins the left
                # operand at once, as the chain above would
                while i + 1 < n and toks[i + 1] == tok:
                    f = toks[i]
                    if kind_of(f) is not None or f[-1] == "(" or "&" in f:   # not a run of '&' either
                        break
                    if f[-1] == ")":
                        if f.count("(") > 1:
                            break               # a chain f(g(x))): as any operand
                        f = flats.get(f) or _flat(f, flats)
                        if f is None:
                            return None
                    else:
                        f = leaf(f) or name_leaf(f)
                    left = values[-1]    # mk_binary(cls, left, f), inlined
                    t = BinM()
                    t.left = left
                    t.right = f
                    t._hash = hash((tag, left._hash, f._hash))
                    t._size = 1 + left._size + f._size
                    t.__class__ = cls
                    values[-1] = t
                    i += 2
        elif kind == _K_RPAR:
            if not _close(len(tok), ops, values, deferred):
                return None                     # unbalanced ')'
        elif kind == _K_LPAR:
            if not prev:                        # application of a finished primary
                _reduce(_APP_LEVEL, ops, values, deferred)
            opush((_T_CALL, 0, vpop(), []))
            operand = True
        elif kind == _K_COMMA:
            _reduce(0, ops, values, deferred)
            if not ops or ops[-1][0] != _T_CALL:
                return None                     # ',' outside an argument list
            ops[-1][3].append(vpop())
            operand = True
        else:
            return None
    if operand:
        return None
    _reduce(0, ops, values, deferred)
    if ops:
        return None                             # an unclosed '('
    if deferred:
        from .ops import bind_constant_names
        return bind_constant_names(values[0])
    return values[0]

"""β-normalisation in normal order, iterative, with a step and size bound.

The normaliser is an environment machine: a term is reduced to weak head normal form by
unwinding its application spine and binding λ-variables to unevaluated closures
(call-by-name, so the leftmost-outermost redex is always contracted first), then read back
under binders with fresh variable names. It runs as a recursive function (``_normalize_fast``:
Python's call stack holds the continuations, the last argument of a neutral spine is a loop, and
a neutral head's arguments need no closures) up to ``FAST_DEPTH`` nested calls; a deeper term is
normalised afresh by the same machine over an explicit stack (``_normalize``), so a 10,000-deep
term normalises. A closure's normal form is memoised once computed, so an argument
used many times is normalised once. Every binder in the result is named after its source binder,
renamed (``x1``, ``x2``…) only where that name is already in scope or free in the input.

Because of that memo the result may share subterms: ``(\\x.g(x,x))`` applied 30 times to
``a`` gives 62 distinct nodes standing for a tree of 2³² − 3. The size bound applies to the
tree (the size every node caches), so no normal form handed on is larger than ``max_size``
nodes when walked or printed; the work is bounded by ``max_steps`` β-steps and ``max_size``
nodes built.
"""
from __future__ import annotations

from ..errors import NormalizationError
from .ops import free_names
from .terms import (
    SHARED_MIN_SIZE,
    App,
    Binder,
    Const,
    Lam,
    Not,
    Term,
    Var,
    _AppM,
    mk_app,
    mk_binary,
    mk_binder,
    mk_leaf,
    mk_not,
)

__all__ = ["DEFAULT_MAX_SIZE", "DEFAULT_MAX_STEPS", "is_normal", "normalize"]

DEFAULT_MAX_STEPS = 250_000
DEFAULT_MAX_SIZE = 2_000_000

_EMPTY: dict = {}


# A closure (an argument not yet normalised, in the environment it was met in) is a list
# ``[term, env, normal form or None]``: three fields, no class to instantiate (a list is made by
# one instruction; a closure object cost ~1.5k machine instructions). No term is a list.
_CLOSURE = list


# task codes
_EVAL, _CLOS, _MEMO, _APP, _BIND, _UNSCOPE, _UNARY, _BINARY = range(8)


def is_normal(term: Term) -> bool:
    """True when ``term`` has no β-redex. A shared subterm of ``SHARED_MIN_SIZE`` nodes or more is
    visited once, so the work is linear in the distinct nodes (times that constant)."""
    t = term
    while type(t) is App:  # the head redex, if any, first (a redex is commonest there)
        if type(t.fn) is Lam:
            return False
        t = t.fn
    stack = [term]
    seen: set = set()
    while stack:
        t = stack.pop()
        if type(t) is App and isinstance(t.fn, Lam):
            return False
        if t._size >= SHARED_MIN_SIZE:
            if id(t) in seen:
                continue
            seen.add(id(t))
        stack.extend(t.children())
    return True


def normalize(term: Term, *, max_steps: int = DEFAULT_MAX_STEPS,
              max_size: int = DEFAULT_MAX_SIZE) -> Term:
    """The β-normal form of ``term`` (normal order). Raises ``NormalizationError`` when more than
    ``max_steps`` β-steps or ``max_size`` nodes are needed (e.g. untyped, divergent input) or
    when the normal form, as a tree, has more than ``max_size`` nodes (shared subterms counted
    at every occurrence: the input returned unchanged, when normal, is not checked)."""
    if not isinstance(term, Term):
        from .parser import is_nltk_expression, parse
        if not is_nltk_expression(term):
            raise TypeError(f"normalize() needs a Term (parse(text) makes one) or an nltk.sem.logic "
                            f"Expression, got {type(term).__name__}")
        term = parse(term)
    if is_normal(term):
        return term
    try:
        nf = _normalize_fast(term, max_steps, max_size)
    except (_TooDeep, RecursionError):  # deeply nested: the stack machine, from the start
        nf = _normalize(term, max_steps, max_size)
    if nf._size > max_size:
        raise NormalizationError(
            f"β-normal form too large: {nf._size} nodes (counting every occurrence of a shared "
            f"subterm), over the size bound of {max_size:,}")
    return nf


class _TooDeep(Exception):
    """The fast normaliser reached ``FAST_DEPTH`` nested calls."""


#: Nesting depth (of arguments, binders and connectives) up to which the fast normaliser works;
#: deeper terms are normalised by the stack machine ``_normalize`` (started afresh).
FAST_DEPTH = 160


def _too_many_steps(max_steps):
    return NormalizationError(f"β-normalisation exceeded {max_steps} steps (the term may have no "
                              f"normal form: is it well-typed?)")


def _too_large(max_size):
    return NormalizationError(f"β-normalisation exceeded the size bound of {max_size} nodes (the term "
                              f"may have no normal form: is it well-typed?)")


def _fresh(x: str, inscope: dict, avoid: set) -> str:
    """``x``, or ``stem1``, ``stem2``… : the first not in scope and not free in the input."""
    if x not in inscope and x not in avoid:
        return x
    i = 1
    stem = x.rstrip("0123456789") or x
    while f"{stem}{i}" in inscope or f"{stem}{i}" in avoid:
        i += 1
    return f"{stem}{i}"


def _whnf(t: Term, env: dict, steps: int, max_steps: int) -> tuple:
    """Weak head normal form of ``t`` in ``env``: unwind the spine, its arguments made closures
    (a variable or constant shared, never wrapped), and contract head redexes, counting β-steps
    against ``max_steps``. Returns ``(the term it stopped at, its env, the arguments last first,
    steps)``. Both machines below use it."""
    args: list = []
    while True:
        tt = type(t)
        if tt is App:
            a = t.arg
            ta = type(a)
            if ta is Var:
                v = env.get(a.name)
                args.append(a if v is None else v)  # share, never wrap a variable
            elif ta is Const:
                args.append(a)
            else:
                args.append([a, env, None])
            t = t.fn
        elif tt is Var:
            v = env.get(t.name)
            if v is None:
                break
            if type(v) is _CLOSURE:
                if v[2] is not None:
                    t, env = v[2], _EMPTY
                else:
                    t, env = v[0], v[1]
            else:
                t, env = v, _EMPTY
                if type(t) is Var:
                    break
        elif tt is Lam and args:
            env = dict(env)
            while type(t) is Lam and args:
                env[t.var.name] = args.pop()
                t = t.body
                steps += 1
            if steps > max_steps:
                raise _too_many_steps(max_steps)
        else:
            break
    return t, env, args, steps


def _normalize_fast(term: Term, max_steps: int, max_size: int) -> Term:
    """The same machine as ``_normalize`` (same order of evaluation, same closures and memo, same
    names, same counts against the bounds), written as a recursive function: Python's own call
    stack holds the continuations, which is several times cheaper than a stack of task tuples.
    It gives up (``_TooDeep``) past ``FAST_DEPTH`` nested calls, well inside Python's recursion
    limit (a ``RecursionError``, from a caller already deep, gives up too); the caller then runs
    ``_normalize``. Nothing it made is shared with that run (its closures are its own)."""
    inscope: dict[str, int] = {}
    avoid = None   # the input's free names, computed when a binder is first read back
    steps = built = 0
    Closure = _CLOSURE
    AppM = _AppM   # the mutable twin of App (terms.mk_app)

    def nf(t, env, depth):
        nonlocal steps, built, avoid
        if depth > FAST_DEPTH:
            raise _TooDeep
        # the last argument of a neutral spine is normalised in this loop, not by a call (so a
        # chain f(g(h(…))) or (\x.f(x))((\x.f(x))(…)) costs no depth): what is left to do
        # once it is known waits here as (the head so far, the closure to memoise, nodes made)
        pending = []
        while True:
            # a neutral head (a constant, or a variable the environment leaves a variable): its
            # arguments are normalised where they stand, in order, as the machine would force
            # the closures it made for them (no one else could reach those closures)
            h = t
            while type(h) is App:
                h = h.fn
            th = type(h)
            if th is Var:
                v = env.get(h.name)
                if v is None:
                    th = Const          # free: neutral
                elif type(v) is Var:
                    h, th = v, Const    # a variable read back: neutral
            if th is Const:
                if type(t) is not App:
                    r = h
                    break
                a = t.arg
                f = t.fn
                count = 1
                if type(f) is not App and type(a) is App:
                    # a chain of unary applications of neutral heads, f(g(h(…))): the heads in
                    # one loop (each waits for the normal form of its argument, as below)
                    heads = [h]
                    last, known = f, h  # the last head met and what it stands for (F(F(F(x))))
                    while True:
                        g = a.fn
                        if g is not last:
                            tg = type(g)
                            if tg is Var:
                                v = env.get(g.name)
                                if v is None:
                                    v = g
                                elif type(v) is not Var:
                                    break       # a bound argument: not neutral
                            elif tg is Const:
                                v = g
                            else:
                                break
                            last, known = g, v
                        heads.append(known)
                        a = a.arg
                        while type(a) is App and a.fn is last:   # the same head again: no look-up
                            heads.append(known)
                            a = a.arg
                        if type(a) is not App:
                            break
                    h = heads.pop()
                    if heads:
                        pending.append(heads)
                if type(f) is App:      # the arguments before the last, in order
                    spine = []
                    while type(f) is App:
                        spine.append(f.arg)
                        f = f.fn
                    count += len(spine)
                    for b in reversed(spine):
                        tb = type(b)
                        if tb is Var:
                            v = env.get(b.name)
                            if v is not None:
                                if type(v) is Closure:
                                    b = v[2]
                                    if b is None:
                                        b = v[2] = nf(v[0], v[1], depth + 1)
                                else:
                                    b = v
                        elif tb is not Const:
                            b = nf(b, env, depth + 1)
                        h = mk_app(h, b)
                # the last argument
                ta = type(a)
                if ta is Var:
                    v = env.get(a.name)
                    if v is not None:
                        if type(v) is Closure:
                            a = v[2]
                            if a is None:
                                pending.append((h, v, count))
                                t, env = v[0], v[1]
                                continue
                        else:
                            a = v
                elif ta is not Const:
                    pending.append((h, None, count))
                    t = a
                    continue
                r = mk_app(h, a)
                built += count
                break
            # _whnf, inlined; it stops early when a β-step leaves no arguments and an application
            # (its head may be neutral: then the loop above normalises it in place, without the
            # closures the unwinding would make for arguments it then forces at once)
            args = []
            while True:
                tt = type(t)
                if tt is App:
                    a = t.arg
                    ta = type(a)
                    if ta is Var:
                        v = env.get(a.name)
                        args.append(a if v is None else v)
                    elif ta is Const:
                        args.append(a)
                    else:
                        args.append([a, env, None])
                    t = t.fn
                elif tt is Var:
                    v = env.get(t.name)
                    if v is None:
                        break
                    if type(v) is Closure:
                        if v[2] is not None:
                            t, env = v[2], _EMPTY
                        else:
                            t, env = v[0], v[1]
                    else:
                        t, env = v, _EMPTY
                        if type(t) is Var:
                            tt = Var
                            break
                elif tt is Lam and args:
                    env = dict(env)
                    while type(t) is Lam and args:
                        env[t.var.name] = args.pop()
                        t = t.body
                        steps += 1
                    if steps > max_steps:
                        raise _too_many_steps(max_steps)
                    if not args and type(t) is App:
                        break
                else:
                    break
            if tt is Lam and not args and type(t) is App:
                continue
            if tt is Var or tt is Const:
                head = t
            elif tt is Not:
                head = mk_not(nf(t.body, env, depth + 1))
                built += 1
            elif isinstance(t, Binder):
                names = []
                while type(t) is tt:
                    names.append(t.var)
                    t = t.body
                env = dict(env)
                if avoid is None:
                    avoid = free_names(term)
                chosen = []
                for v in names:
                    x = v.name
                    y = _fresh(x, inscope, avoid)
                    inscope[y] = inscope.get(y, 0) + 1
                    if y is not x:      # renamed (else the source's own variable, immutable)
                        v = mk_leaf(Var, y)
                    env[x] = v
                    chosen.append(v)
                head = nf(t, env, depth + 1)
                for v in chosen:
                    c = inscope[v.name] - 1
                    if c:
                        inscope[v.name] = c
                    else:
                        del inscope[v.name]
                for v in reversed(chosen):
                    head = mk_binder(tt, v, head)
                built += len(chosen)
            else:
                # a left-nested chain of one connective (a & b & c …) at one depth
                rights = [t.right]
                left = t.left
                while type(left) is tt:
                    rights.append(left.right)
                    left = left.left
                head = nf(left, env, depth + 1)
                for r in reversed(rights):
                    # a predication of one leaf (p(x), the commonest conjunct) at once
                    if type(r) is App and type(r.fn) is Const and (type(r.arg) is Var or type(r.arg) is Const):
                        a = r.arg
                        v = env.get(a.name) if type(a) is Var else None
                        if type(v) is Closure:
                            r = nf(r, env, depth + 1)
                        else:
                            r = mk_app(r.fn, a if v is None else v)
                            built += 1
                            if built > max_size:
                                raise _too_large(max_size)
                    else:
                        r = nf(r, env, depth + 1)
                    head = mk_binary(tt, head, r)
                built += len(rights)
            if not args:
                r = head
                break
            if built > max_size:
                raise _too_large(max_size)
            for k in range(len(args) - 1, -1, -1):
                c = args[k]
                if type(c) is Closure:
                    a = c[2]
                    if a is None:
                        if k == 0:
                            pending.append((head, c, len(args)))
                            t, env = c[0], c[1]
                            break
                        a = c[2] = nf(c[0], c[1], depth + 1)
                    head = mk_app(head, a)
                else:
                    head = mk_app(head, c)
            else:
                built += len(args)
                r = head
                break
        while pending:
            p = pending.pop()
            if type(p) is list:     # the heads of a unary chain, outermost first
                for h in reversed(p):
                    a = AppM()    # mk_app(h, r), inlined
                    a.fn = h
                    a.arg = r
                    a._hash = hash((3, h._hash, r._hash))
                    a._size = 1 + h._size + r._size
                    a.__class__ = App
                    r = a
                built += len(p)
                continue
            h, c, k = p
            if c is not None:
                c[2] = r
            a = AppM()    # mk_app(h, r), inlined
            a.fn = h
            a.arg = r
            a._hash = hash((3, h._hash, r._hash))
            a._size = 1 + h._size + r._size
            a.__class__ = App
            r = a
            built += k
        if built > max_size:
            raise _too_large(max_size)
        return r

    return nf(term, _EMPTY, 0)


def _normalize(term: Term, max_steps: int, max_size: int) -> Term:
    avoid_free = None  # the input's free names, computed when a binder is first read back
    inscope: dict[str, int] = {}
    steps = 0
    built = 0
    out: list[Term] = []
    tasks: list = [(_EVAL, term, _EMPTY)]
    pop, push = tasks.pop, tasks.append

    while tasks:
        task = pop()
        code = task[0]
        if code == _EVAL:
            t, env = task[1], task[2]
            t, env, args, steps = _whnf(t, env, steps, max_steps)
            tt = type(t)
            if args:
                if (tt is Var or tt is Const) and not any(type(c) is _CLOSURE for c in args):
                    # a predication of normal arguments: build it at once
                    for c in reversed(args):
                        t = mk_app(t, c)
                    built += len(args)
                    if built > max_size:
                        raise _too_large(max_size)
                    out.append(t)
                    continue
                push((_APP, len(args)))
                for c in args:
                    push((_CLOS, c))
            if tt is Var or tt is Const:
                out.append(t)
            elif isinstance(t, Binder):
                names = []
                while type(t) is tt:
                    names.append(t.var)
                    t = t.body
                chosen = []
                env = dict(env)
                if avoid_free is None:
                    avoid_free = free_names(term)
                for v in names:
                    x = y = v.name
                    if y in inscope or y in avoid_free:
                        i = 1
                        stem = x.rstrip("0123456789") or x
                        while f"{stem}{i}" in inscope or f"{stem}{i}" in avoid_free:
                            i += 1
                        y = f"{stem}{i}"
                    inscope[y] = inscope.get(y, 0) + 1
                    if y is not x:
                        v = Var(y)
                    env[x] = v
                    chosen.append(v)
                push((_BIND, tt, chosen))
                push((_UNSCOPE, chosen))
                push((_EVAL, t, env))
            elif tt is Not:
                push((_UNARY,))
                push((_EVAL, t.body, env))
            else:
                # a left-nested chain of one connective (a & b & c …) in one task
                rights = [t.right]
                left = t.left
                while type(left) is tt:
                    rights.append(left.right)
                    left = left.left
                push((_BINARY, tt, len(rights)))
                for r in rights:
                    push((_EVAL, r, env))
                push((_EVAL, left, env))
        elif code == _CLOS:
            c = task[1]
            if type(c) is not _CLOSURE:
                out.append(c)  # an already normal term (a variable, constant or shared result)
            elif c[2] is not None:
                out.append(c[2])
            else:
                push((_MEMO, c))
                push((_EVAL, c[0], c[1]))
        elif code == _MEMO:
            task[1][2] = out[-1]
        elif code == _APP:
            n = task[1]
            base = len(out) - n - 1
            fn = out[base]
            for i in range(base + 1, len(out)):
                fn = mk_app(fn, out[i])
            del out[base:]
            out.append(fn)
            built += n
        elif code == _UNSCOPE:
            for v in task[1]:
                c = inscope[v.name] - 1
                if c:
                    inscope[v.name] = c
                else:
                    del inscope[v.name]
        elif code == _BIND:
            cls, chosen = task[1], task[2]
            body = out.pop()
            for v in reversed(chosen):
                body = mk_binder(cls, v, body)
            out.append(body)
            built += len(chosen)
        elif code == _UNARY:
            out.append(Not(out.pop()))
            built += 1
        else:
            cls, n = task[1], task[2]
            base = len(out) - n - 1
            acc = out[base]
            for i in range(base + 1, len(out)):
                acc = mk_binary(cls, acc, out[i])
            del out[base:]
            out.append(acc)
            built += n
        if built > max_size:
            raise _too_large(max_size)
    return out[0]

"""An independent model of the planning domain in plain Python (the test oracle for optimality):
the thesis axioms (A3 causal), on_top -> connected, the three ramifications (a lost contact ends
on_top, a container's content moves with it, a move ends the mover's support), the constraints and
the body."""
from collections import deque
from itertools import permutations

HANDS = ("left_hand", "right_hand")


# ----------------------------------------------------------------- an independent model in Python

def closure(prim):
    """Derived facts of the static axioms: A1, A2, A4 and on_top -> connected, to a fixpoint
    (A3 is causal: see successors)."""
    facts = set(prim)
    while True:
        new = set()
        cont = [f[1:] for f in facts if f[0] == "contained"]
        on = [f[1:] for f in facts if f[0] == "on_top"]
        for y, x in cont:
            for z, y2 in on:
                if y2 == y:
                    new.add(("on_top", z, x))            # A1
            for z, y2 in cont:
                if y2 == y:
                    new.add(("contained", z, x))         # A2
            for y2, z in on:
                if y2 == y:
                    new.add(("on_top", x, z))            # A4
        for x, y in on:
            new.add(("connected", x, y))
        if new <= facts:
            return frozenset(facts)
        facts |= new


def consistent(facts):
    import networkx as nx
    for pred in ("on_top", "contained"):
        g = nx.DiGraph([f[1:] for f in facts if f[0] == pred])
        if any(a == b for a, b in g.edges) or not nx.is_directed_acyclic_graph(g):
            return False
    return True


EFFECTS = {  # name -> (adds, dels) over argument positions
    "cut": ([("divided", 1)], []),
    "put_on_top": ([("on_top", 0, 1), ("moved", 0)], []),
    "take_down": ([("moved", 0)], [("connected", 0, 1)]),
    "hide": ([("contained", 0, 1), ("moved", 0)], []),
    "push": ([("moved", 1)], []),
}


PINNED = {"push"}   # actions whose patient must rest (reasoner/axioms/body.toml, patient_unheld)


def riders(full, obj, held):
    """What lifting ``obj`` lifts: what stands on or in it (on_top, contained), up the stack, held by
    no hand (body.toml: carried)."""
    out, todo = set(), [obj]
    while todo:
        o = todo.pop()
        for f in full:
            if f[0] in ("on_top", "contained") and f[2] == o and f[1] != obj and f[1] not in out:
                out.add(f[1])
                todo.append(f[1])
    return out - held


def successors(prim, objects, names):
    full = closure(prim)
    held = {f[2] for f in prim if f[0] == "holding"}
    busy = {f[1] for f in prim if f[0] == "holding"}
    lifts = {o: riders(full, o, held) for o in held}
    carried = set().union(*lifts.values())
    for h in HANDS:
        for o in objects:
            if h not in busy and o not in held and o not in carried:
                yield ("grasp", h, o), prim | {("holding", h, o)}
            if ("holding", h, o) in prim:
                yield ("ungrasp", h, o), prim - {("holding", h, o)}
    for name in names:
        adds, dels = EFFECTS[name]
        for x, y in permutations(objects, 2):
            if x not in held or (y in held and name in PINNED):   # the body: tool held, a carried patient rests
                continue
            if y in lifts[x] or (y in carried and name in PINNED):   # no tool works on what it lifts
                continue
            args = (x, y)
            add = {(p, *(args[i] for i in ix)) for p, *ix in adds}
            dele = {(p, *(args[i] for i in ix)) for p, *ix in dels}
            dele |= {("on_top", f[1], f[2]) for f in dele if f[0] == "connected" and ("on_top", f[1], f[2]) in prim}
            if ("moved", x) in add or ("moved", y) in add:
                movers = [a[1] for a in add if a[0] == "moved"]
                add |= {("moved", f[2]) for f in full if f[0] == "contained" and f[1] in movers}
                # move_ends_support: a mover leaves what it stood on and what held it, unless that
                # moves too or the action puts it there again
                moving = {a[1] for a in add if a[0] == "moved"}
                dele |= {f for f in prim if f not in add and (
                    (f[0] == "on_top" and f[1] in moving and f[2] not in moving) or
                    (f[0] == "contained" and f[2] in moving and f[1] not in moving))}
            cut = [a[1] for a in add if a[0] == "divided"]   # A3 (causal): what a cut thing held
            add |= {("divided", f[2]) for f in full if f[0] == "contained" and f[1] in cut}
            if add & dele:
                continue
            nxt = (prim - dele) | add
            after = closure(nxt)
            if not consistent(after) or any(f in after for f in dele):
                continue
            yield (name, x, y), frozenset(nxt)


def bfs(init, objects, names, goal, limit=8):
    start = frozenset(init)
    frontier, seen = deque([(start, 0)]), {start}
    while frontier:
        state, d = frontier.popleft()
        if goal <= closure(state):
            return d
        if d == limit:
            continue
        for _, nxt in successors(state, objects, names):
            if nxt not in seen:
                seen.add(nxt)
                frontier.append((nxt, d + 1))
    return None


def fmt(f):
    return f"{f[0]}({','.join(f[1:])})"


def random_problem(rng, n_objects, names):
    objects = ["knife", "cup", "bowl", "plate", "ball", "box"][:n_objects]
    state, seen = frozenset(), []
    for _ in range(rng.randint(3, 8)):
        options = sorted(successors(state, objects, names), key=str)
        if not options:
            break
        _, state = rng.choice(options)
        seen.append(state)
    facts = sorted(f for f in closure(state) if f[0] != "holding")
    if not facts:  # only grasps so far: cut with what is held
        return random_problem(rng, n_objects, names)
    goal = frozenset(rng.sample(facts, min(len(facts), rng.randint(1, 4)))) if facts else frozenset()
    return objects, goal



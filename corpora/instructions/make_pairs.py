"""Write corpora/instructions/pairs.jsonl: English kitchen instructions and their meanings (issue 27).

The sentence frames and the meaning of each frame below are written by hand; this script fills
their slots with verbs and kitchen objects (``random.Random(27)``) and writes one JSON object a
line: ``id``, ``text``, ``semantics`` (the goal in the planner's predicates, written from the
frame, never by a parser), ``verbs`` (the verbs it uses), ``split`` and, where the instruction
needs an object it does not name (the thing "uncover" takes off, what pushes), ``objects``.

Held-out split by verb: a pair is ``test`` when one of its verbs is a held-out verb (none of
them occurs in a training pair), so the learner never sees the verbs it is tested on and must
reach them through WordNet. Run from the repository root: ``python corpora/instructions/make_pairs.py``.
"""
from __future__ import annotations

import json
import random
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
SEED = 27

# verb classes: (training verbs, held-out verbs)
DIVIDE = (["cut", "chop", "divide"], ["slice", "dice", "mince", "carve", "hack", "split", "halve", "quarter"])
PLACE = (["put", "place", "move"], ["set", "lay", "position", "rest", "stack", "deposit", "tuck"])
HIDE = (["hide"], ["conceal", "bury"])
MOVE_TO = (["move"], ["slide", "drag", "transfer"])   # "... to the tray"
PUSH = (["push", "move"], ["shove", "nudge", "poke", "slide", "drag", "roll"])
UNCOVER = (["uncover"], ["reveal", "expose", "unveil"])

FOOD = ["tomato", "cucumber", "carrot", "bread", "apple", "banana", "lemon", "onion", "lettuce",
        "broccoli", "corn", "steak", "fish", "chicken", "salmon", "meat"]
EDGE_TOOL = ["knife", "cleaver"]
SURFACE = ["plate", "tray"]
CONTAINER = ["bowl", "pot", "mug", "cup", "jar", "box", "glass"]
THING = FOOD + ["ball", "book", "sponge", "egg"]
PUSHER = ["spoon", "fork", "spatula", "whisk"]


MASS = {"meat", "salmon", "fish", "corn", "lettuce", "broccoli", "bread", "chicken"}


def det(rng, noun: str) -> str:
    """"the", or now and then "a"/"an" (never before a mass noun)."""
    if noun in MASS or rng.random() < 0.6:
        return "the"
    return "an" if noun[0] in "aeiou" else "a"


# A frame: (pattern, meaning, verb classes of its slots v0, v1, ...). Slots: {v0} {v1} verbs,
# {f} {f2} food, {t} an edge tool, {s} a surface, {c} a container, {x} a thing, {o} a pusher,
# {df} {dx} {dc} a determiner of that object. Patterns ending in '!' need the extra objects named after '!' present.
FRAMES = [
    ("{v0} {df} {f}", "divided({f})", [DIVIDE]),
    ("{v0} the {f} with the {t}", "divided({f})", [DIVIDE]),
    ("{v0} {df} {f} using the {t}", "divided({f})", [DIVIDE]),
    ("{V0} the {f}.", "divided({f})", [DIVIDE]),
    ("{v0} the {x} on the {s}", "on_top({x},{s})", [PLACE]),
    ("{v0} {dx} {x} onto the {s}", "on_top({x},{s})", [PLACE]),
    ("{v0} the {x} in the {c}", "contained({c},{x})", [PLACE]),
    ("{v0} the {x} into {dc} {c}", "contained({c},{x})", [PLACE]),
    ("{v0} the {x} to the {s}", "on_top({x},{s})", [MOVE_TO]),
    ("{v0} the {x} in the {c}", "contained({c},{x})", [HIDE]),
    ("{v0} {dx} {x} inside the {c}", "contained({c},{x})", [HIDE]),
    ("{v0} the {x} under the {c}", "contained({c},{x})", [HIDE]),
    ("{v0} the {c} with the {o}", "moved({c})", [PUSH]),
    ("{v0} {dc} {c}!{o}", "moved({c})", [PUSH]),
    ("{v0} the {x}!{c}", "appear({x})", [UNCOVER]),
    ("{V0} the {x}.!{c}", "appear({x})", [UNCOVER]),
    ("{v0} the {f} and {v1} it on the {s}", "divided({f}) & on_top({f},{s})", [DIVIDE, PLACE]),
    ("{v0} the {f} with the {t} and {v1} it into the {c}", "divided({f}) & contained({c},{f})", [DIVIDE, PLACE]),
    ("{v0} the {f}, then {v1} it on the {s}", "then(divided({f}),on_top({f},{s}))", [DIVIDE, PLACE]),
    ("{V0} the {f}. {V1} it in the {c}.", "then(divided({f}),contained({c},{f}))", [DIVIDE, PLACE]),
    ("{v0} the {x} on the {s} and then {v1} the {f}", "then(on_top({x},{s}),divided({f}))", [PLACE, DIVIDE]),
    ("{v0} the {f} and {v1} the {f2}", "divided({f}) & divided({f2})", [DIVIDE, DIVIDE]),
    ("{v0} the {x} in the {c} then {v1} the {c} with the {o}", "then(contained({c},{x}),moved({c}))", [HIDE, PUSH]),
    ("{v0} the {x} under the {c} then {v1} it", "then(contained({c},{x}),appear({x}))", [HIDE, UNCOVER]),
    # coordinated objects, "them", and a verb left out after "then" (ellipsis)
    ("{v0} the {f} and the {f2}", "divided({f}) & divided({f2})", [DIVIDE]),
    ("{v0} the {x} and the {f} in the {c}", "contained({c},{x}) & contained({c},{f})", [PLACE]),
    ("{v0} the {f} and the {f2}, then {v1} them on the {s}",
     "then((divided({f}) & divided({f2})),(on_top({f},{s}) & on_top({f2},{s})))", [DIVIDE, PLACE]),
    ("{V0} the {x} in the {c}. Then the {f}.", "then(contained({c},{x}),contained({c},{f}))", [PLACE]),
    ("{v0} the {f}, then the {f2}", "then(divided({f}),divided({f2}))", [DIVIDE]),
    # "until": the state named is reached as well
    ("{v0} the {c} until it is on the {s}", "moved({c}) & on_top({c},{s})", [PUSH]),
]

TRAIN_PER_VERB = 4   # instances of a frame per training verb (a pair of verbs: per verb of its first slot)
TEST_PER_VERB = 2


def fill(rng, pattern: str, meaning: str, verbs: list[str]) -> tuple[str, str, list[str]]:
    pattern, _, extra = pattern.partition("!")
    slots = {"f": rng.choice(FOOD), "t": rng.choice(EDGE_TOOL), "s": rng.choice(SURFACE),
             "c": rng.choice(CONTAINER), "x": rng.choice(THING), "o": rng.choice(PUSHER)}
    slots["f2"] = rng.choice([f for f in FOOD if f != slots["f"]])
    slots["x"] = slots["x"] if slots["x"] != slots["f"] else rng.choice([x for x in THING if x != slots["f"]])
    for n, v in enumerate(verbs):
        slots[f"v{n}"], slots[f"V{n}"] = v, v.capitalize()
    for k in "fxc":
        slots[f"d{k}"] = det(rng, slots[k])
    objects = [slots[e.strip("{}")] for e in extra.split(",")] if extra else []
    return pattern.format(**slots), meaning.format(**slots), objects


def pairs() -> list[dict]:
    rng = random.Random(SEED)
    out, seen = [], set()
    for n, (pattern, meaning, classes) in enumerate(FRAMES, 1):
        for split, per in (("train", TRAIN_PER_VERB), ("test", TEST_PER_VERB)):
            pick = 0 if split == "train" else 1
            for verb in classes[0][pick]:
                for _ in range(per):
                    # held out: the first verb is held out; a second is either (a held-out pair may mix)
                    rest = [rng.choice(c[pick] if split == "train" else c[0] + c[1]) for c in classes[1:]]
                    verbs = [verb, *rest]
                    text, sem, objects = fill(rng, pattern, meaning, verbs)
                    if text in seen:
                        continue
                    seen.add(text)
                    row = {"id": f"{split}-{n:02d}-{len(out) + 1:03d}", "text": text, "semantics": sem,
                           "verbs": sorted(set(verbs)), "split": split}
                    if objects:
                        row["objects"] = objects
                    out.append(row)
    return out


def main() -> int:
    rows = pairs()
    held = {v for c in (DIVIDE, PLACE, HIDE, MOVE_TO, PUSH, UNCOVER) for v in c[1]}
    assert not any(set(r["verbs"]) & held for r in rows if r["split"] == "train")
    header = ("# English kitchen instructions and their meanings (issue 27), made by "
              "corpora/instructions/make_pairs.py (hand-written frames, random.Random(27)); split by verb\n")
    text = header + "".join(json.dumps(r) + "\n" for r in rows)
    (HERE / "pairs.jsonl").write_text(text, encoding="utf-8")
    n_train = sum(r["split"] == "train" for r in rows)
    print(f"{len(rows)} pairs: {n_train} train, {len(rows) - n_train} test", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

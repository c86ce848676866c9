"""Generate the MANIAC-style training and test corpora (deterministic, seed 2015).

    python corpora/maniac/make_corpora.py      # rewrites train.jsonl and test_chains.jsonl

The annotation patterns are the thesis's Table 6.1 (§6.3) (one per MANIAC action); the objects vary across
versions as MANIAC's do. Nothing here is copied from the MANIAC dataset: the pairs are written
from the patterns. Test chains use segment ids (``object_014``) as perception would, and include
actions training never shows (``slicing``, ``dicing``, ``carving``, ``sawing``, ``shoving``,
``concealing``, ``shaking``) whose expected meaning follows WordNet's placement of the verb
(slice/dice/carve/saw under cut.v.01, shove under push.v.01, conceal a synonym of hide.v.01);
``shaking`` has no trained neighbour, so its expected meaning is the bare action template.
"""
from __future__ import annotations

import json
import random
from pathlib import Path

HERE = Path(__file__).resolve().parent

# action -> (meaning pattern over x=subject, y=patient; subject pool; patient pool)
PATTERNS = {
    "chopping": ("chopping({x},{y}) -> divided({y})", ["cleaver", "knife"],
                 ["carrot", "cucumber", "onion", "potato", "pepper", "tomato", "banana", "bread", "apple", "lemon"]),
    "cutting": ("cutting({x},{y}) -> divided({y})", ["spatula", "knife", "cleaver", "fork"],
                ["pepper", "bread", "tomato", "cucumber", "apple", "banana", "lemon", "onion"]),
    "stirring": ("stirring({x},{y})", ["spoon", "spatula", "fork"], ["bucket", "bowl", "pot", "cup", "mug", "jar", "glass"]),
    "take_down": ("take_down({x},{y}) -> -connected({x},{y}) & moved({x})",
                  ["cup", "bowl", "lid", "box", "book", "mug", "can", "plate"], ["bucket", "plate", "jar", "pot", "tray"]),
    "put_on_top": ("put_on_top({x},{y}) -> on_top({x},{y}) & moved({x})",
                   ["cup", "bowl", "lid", "box", "book", "mug", "can", "plate"], ["bucket", "plate", "jar", "pot", "tray"]),
    "hiding": ("hiding({x},{y}) -> contained({x},{y}) & moved({x})",
               ["bucket", "box", "cup", "bowl", "pot", "mug"], ["ball", "apple", "lemon", "sponge", "can", "banana"]),
    "pushing": ("pushing({x},{y}) -> moved({y})", ["hand", "spatula", "spoon", "book"],
                ["box", "ball", "can", "cup", "bowl", "jar"]),
    "uncover": ("uncover({x},{y}) -> appear({y}) & moved({x})", ["box", "bucket", "cup", "bowl", "lid", "pot"],
                ["apple", "ball", "lemon", "sponge", "banana", "can"]),
}
# thesis Table 6.1, version 1 of each action
TABLE_6_1 = {"chopping": ("cleaver", "carrot"), "cutting": ("spatula", "pepper"), "stirring": ("spoon", "bucket"),
             "take_down": ("cup", "bucket"), "put_on_top": ("cup", "bowl"), "hiding": ("bucket", "ball"),
             "pushing": ("hand", "box"), "uncover": ("box", "apple")}

UNSEEN = {  # unseen action -> meaning pattern it should inherit (see the module docstring)
    "slicing": "slicing({x},{y}) -> divided({y})", "dicing": "dicing({x},{y}) -> divided({y})",
    "carving": "carving({x},{y}) -> divided({y})", "sawing": "sawing({x},{y}) -> divided({y})",
    "shoving": "shoving({x},{y}) -> moved({y})",
    "concealing": "concealing({x},{y}) -> contained({x},{y}) & moved({x})", "shaking": "shaking({x},{y})",
}
TASKS = {  # the 8 MANIAC tasks as chains of action kinds
    "making a sandwich": ["uncover", "put_on_top", "cutting", "put_on_top", "slicing", "take_down", "pushing"],
    "cutting vegetables": ["chopping", "dicing", "cutting", "pushing", "carving", "chopping", "take_down"],
    "stirring a drink": ["uncover", "stirring", "shaking", "take_down", "pushing", "stirring", "put_on_top"],
    "stacking": ["put_on_top", "put_on_top", "take_down", "put_on_top", "shoving", "take_down", "put_on_top"],
    "hiding a ball": ["hiding", "pushing", "uncover", "concealing", "shoving", "uncover", "hiding"],
    "sawing a plank": ["sawing", "pushing", "sawing", "take_down", "put_on_top", "shoving", "sawing"],
    "preparing a salad": ["chopping", "slicing", "stirring", "put_on_top", "dicing", "stirring", "take_down"],
    "tidying up": ["take_down", "pushing", "hiding", "put_on_top", "uncover", "concealing", "shaking"],
}
LENGTHS = [2, 3, 4, 5, 6, 7, 4, 5, 3, 6, 5, 4, 7, 2, 5, 4, 6, 3, 5, 4]  # 20 chains, 90 triplets


def meaning(action: str, x: str, y: str) -> str:
    pattern = PATTERNS[action][0] if action in PATTERNS else UNSEEN[action]
    return pattern.format(x=x, y=y)


def train_pairs(rng: random.Random) -> list[dict]:
    out = []
    for action, (_, subjects, patients) in PATTERNS.items():
        seen = set()
        for version in range(1, 16):
            if version == 1:
                x, y = TABLE_6_1[action]
            else:
                while True:
                    x, y = rng.choice(subjects), rng.choice(patients)
                    if x != y and (x, y) not in seen:
                        break
            seen.add((x, y))
            out.append({"id": f"{action}-{version:02d}", "tokens": [x, action, y], "semantics": meaning(action, x, y),
                        "source": "thesis Table 6.1" if version == 1 else "Table 6.1 pattern, generated (seed 2015)"})
    return out


def generated_pairs(n: int, seed: int = 2015) -> list[dict]:
    """``n`` training pairs in the Table 6.1 patterns (actions in turn, objects drawn from each
    action's pools), for the learner's scale benchmark; not written to disk."""
    rng = random.Random(seed)
    actions = list(PATTERNS)
    out = []
    for i in range(n):
        action = actions[i % len(actions)]
        _, subjects, patients = PATTERNS[action]
        while True:
            x, y = rng.choice(subjects), rng.choice(patients)
            if x != y:
                break
        out.append({"id": f"gen-{i + 1:06d}", "tokens": [x, action, y], "semantics": meaning(action, x, y),
                    "source": f"Table 6.1 pattern, generated (seed {seed})"})
    return out


def test_chains(rng: random.Random) -> list[dict]:
    out, tasks = [], list(TASKS)
    for i, length in enumerate(LENGTHS):
        task = tasks[i % len(tasks)]
        ids = rng.sample(range(1, 41), 6)
        triplets = []
        for k in range(length):
            action = TASKS[task][k]
            a, b = rng.sample(ids, 2)
            x, y = f"object_{a:03d}", f"object_{b:03d}"
            triplets.append({"tokens": [x, action, y], "semantics": meaning(action, x, y)})
        out.append({"id": f"chain-{i + 1:02d}", "task": task, "triplets": triplets,
                    "source": "generated from the MANIAC task patterns (seed 2015)"})
    return out


def main() -> None:
    rng = random.Random(2015)
    train = train_pairs(rng)
    chains = test_chains(rng)
    (HERE / "train.jsonl").write_text("".join(json.dumps(r) + "\n" for r in train))
    (HERE / "test_chains.jsonl").write_text("".join(json.dumps(r) + "\n" for r in chains))
    print(f"{len(train)} training pairs, {len(chains)} chains with {sum(len(c['triplets']) for c in chains)} triplets")


if __name__ == "__main__":
    main()

"""Seeded generators for tests, benchmarks and sample corpora: visual sentences and triplet streams."""
from __future__ import annotations

import json
import random
from dataclasses import dataclass
from typing import Iterator
from functools import lru_cache
from importlib import resources

from ..observations import Belief, Triplet, VisualSentence

__all__ = ["Vocabulary", "default_vocabulary", "random_belief", "random_visual_sentence", "simulate_episode",
           "iter_episode"]


@dataclass(frozen=True)
class Vocabulary:
    """Label sets of a visual sentence's slots (open vocabularies; SPEC §1's lists by default)."""
    objects: tuple[str, ...]
    actions: tuple[str, ...]
    grasps: tuple[str, ...]


@lru_cache(maxsize=1)
def default_vocabulary() -> Vocabulary:
    """The 48 objects, 10 actions and 6 grasp codes of SPEC §1 (``vocabulary.json``)."""
    data = json.loads(resources.files(__package__).joinpath("vocabulary.json").read_text(encoding="utf-8"))
    return Vocabulary(tuple(data["objects"]), tuple(data["actions"]), tuple(data["grasps"]))


def random_belief(rng: random.Random, labels, sharpness: float = 3.0) -> Belief:
    """A random distribution over all labels; larger ``sharpness`` gives a more peaked one."""
    return Belief({label: rng.random() ** sharpness + 1e-6 for label in labels})


def random_visual_sentence(rng: random.Random, vocabulary: Vocabulary | None = None, sentence_id: str | None = None) -> VisualSentence:
    v = vocabulary or default_vocabulary()
    return VisualSentence(left_grasp=random_belief(rng, v.grasps), left_object=random_belief(rng, v.objects),
                          action=random_belief(rng, v.actions), right_grasp=random_belief(rng, v.grasps),
                          right_object=random_belief(rng, v.objects), id=sentence_id)


_TOOL_ACTIONS = (("Cut", "FinishedCut"), ("Saw", "FinishedSaw"), ("Assemble", "FinishedAssemble"),
                 ("Spread", "FinishedSpread"), ("Stir", "FinishedStir"), ("Pour", "FinishedPour"))


def simulate_episode(n: int, seed: int = 0, objects: tuple[str, ...] | None = None) -> list[Triplet]:
    """``n`` valid triplets of two hands grasping, using tools on objects and releasing them."""
    return list(iter_episode(n, seed, objects))


def iter_episode(n: int, seed: int = 0, objects: tuple[str, ...] | None = None) -> Iterator[Triplet]:
    """The triplets of ``simulate_episode``, generated one at a time (for live-stream benchmarks).

    The simulated person hesitates now and then (grasps, releases, grasps another), works with
    both hands in parallel, and acts on objects held by the other hand or lying on the table.
    Every triplet is accepted by the on-line parser with the shipped grammar and table.
    """
    rng = random.Random(seed)
    pool = list(objects or ("Knife", "Bread", "Plank", "Saw", "Spoon", "Bowl", "Eggplant", "Cup",
                            "Spreader", "Jelly", "Screwdriver", "Tomato"))
    held: dict[str, str | None] = {"LeftHand": None, "RightHand": None}
    count = 0
    pending: list[Triplet] = []

    def emit(s, a, p):
        nonlocal count
        pending.append(Triplet(subject=s, action=a, patient=p, start=count, end=count))
        count += 1

    while True:
        hand = rng.choice(("LeftHand", "RightHand"))
        other = "RightHand" if hand == "LeftHand" else "LeftHand"
        free = [o for o in pool if o not in held.values()]
        if held[hand] is None:
            obj = rng.choice(free)
            emit(hand, "Grasp", obj)
            if rng.random() < 0.1:  # hesitation: wrong tool, put it back, take another
                emit(hand, "Ungrasp", obj)
                obj = rng.choice([o for o in free if o != obj])
                emit(hand, "Grasp", obj)
            held[hand] = obj
        elif rng.random() < 0.5:
            tool = held[hand]
            patient = held[other] if held[other] is not None and rng.random() < 0.7 else \
                rng.choice([o for o in pool if o not in held.values()])
            act, fin = rng.choice(_TOOL_ACTIONS)
            emit(tool, act, patient)
            emit(tool, fin, patient)
        else:
            emit(hand, "Ungrasp", held[hand])
            held[hand] = None
        for t in pending:
            if t.start >= n:
                return
            yield t
        pending.clear()

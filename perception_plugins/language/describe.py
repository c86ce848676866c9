"""SPEC §9 [3.2]: describing a scene in words with an HMM over (nouns, verb, scene, preposition).

Layers, decoded by Viterbi: START → NN (tool, patient) with P(n1|I)·P(n2|I) (either may be NULL)
→ V with P(v | n1, n2) from the corpus (times P(v|I) when vision gives an action belief)
→ S with P(s | n, v) from the corpus, emitting P(s|I) → P with P(p | s) → END.
The quadruplet is realised as an NP-VP-PP sentence: "A person is cutting the tomato with a
knife in the kitchen." Determiners follow confidence ("the" at P ≥ ``definite``, else "a/an");
when no object reaches ``threshold`` the sentence names the scene alone.
"""
from __future__ import annotations

import json
import re
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from reasoner.errors import MirrorError
from reasoner.fileio import read_text
from reasoner.observations import Belief, Command, VisualSentence

from .stats import LanguageStats, action_given_objects, preposition_given_scene, scene_given
from .vocabulary import ACTIONS, NULL_LABELS, LanguageError, canonical

PREPOSITIONS = ("in", "on", "at", "near", "by", "over")
NULL = None


@dataclass(frozen=True)
class Scene:
    """What vision says about one clip: tool, patient, action and scene beliefs (any may be None)."""
    tool: Belief | None
    patient: Belief | None
    action: Belief | None = None
    scene: Belief | None = None
    id: str | None = None


@dataclass(frozen=True)
class Quadruplet:
    """The decoded T = {n, v, s, p}: tool and patient nouns (or None), verb, scene, preposition."""
    tool: str | None
    patient: str | None
    verb: str | None
    scene: str
    preposition: str
    score: float


@dataclass(frozen=True)
class Description:
    id: str | None
    sentence: str
    quadruplet: Quadruplet

    def to_json(self) -> dict:
        q = self.quadruplet
        return {"id": self.id, "sentence": self.sentence, "tool": q.tool, "patient": q.patient, "verb": q.verb,
                "scene": q.scene, "preposition": q.preposition, "score": q.score}


def _objects(belief: Belief | None, stats: LanguageStats, threshold: float) -> dict[str | None, float]:
    """P(n|I) over known objects plus NULL, whose mass is the larger of ``threshold`` and null labels'."""
    out: dict[str | None, float] = {}
    null = threshold
    for label, p in (belief.p.items() if belief else ()):
        key = canonical(label)
        if key in NULL_LABELS:
            null = max(null, p)
        elif stats.has("object", key):
            out[key] = out.get(key, 0.0) + p
        else:
            raise LanguageError(f"no statistics for object {label!r}; extend the vocabulary with stats_for()")
    out[NULL] = null
    total = sum(out.values())
    return {k: v / total for k, v in out.items()}


def viterbi(scene: Scene, stats: LanguageStats, actions: Sequence[str] = ACTIONS, use_corpus: bool = True,
            threshold: float = 0.25, scenes: Sequence[str] | None = None,
            prepositions: Sequence[str] = PREPOSITIONS) -> Quadruplet:
    """The most likely quadruplet (Viterbi over the four layers; ties broken by label order)."""
    scenes = tuple(scenes or stats.names("scene"))
    if not scenes:
        raise LanguageError("the statistics have no scene classes")
    tools, patients = _objects(scene.tool, stats, threshold), _objects(scene.patient, stats, threshold)
    p_scene = _scene_belief(scene.scene, scenes)
    p_action = {a: 1.0 for a in actions}
    if scene.action is not None:
        given = {canonical(k): v for k, v in scene.action.p.items()}
        p_action = {a: given.get(a, 0.0) for a in actions}
        if sum(p_action.values()) <= 0:
            p_action = {a: 1.0 for a in actions}
    # layers 1-2: (n1, n2) then v; the state of layer 2 is (n1, n2, v)
    best2: dict[tuple, float] = {}
    for n1, p1 in sorted(tools.items(), key=_key):
        for n2, p2 in sorted(patients.items(), key=_key):
            if n1 is NULL and n2 is NULL:
                continue
            if use_corpus:
                pv = action_given_objects(stats, n1, n2, actions)
            else:
                pv = {a: 1.0 / len(actions) for a in actions}
            for v in actions:
                best2[(n1, n2, v)] = p1 * p2 * pv[v] * p_action[v]
    # layer 3: scene, conditioned on nouns and verb
    best3: dict[str, tuple[float, tuple]] = {}
    for s in scenes:
        candidates = []
        for state, score in best2.items():  # states span only the labels the beliefs name
            n1, n2, v = state
            ps = scene_given(stats, s, (n1, n2), v, scenes) if use_corpus else 1.0 / len(scenes)
            candidates.append((score * ps * p_scene[s], state))
        best3[s] = max(candidates, key=lambda c: c[0])  # first maximum in label order wins ties
    # layer 4: preposition given scene
    final = []
    for s, (score, state) in best3.items():
        for p in prepositions:
            pp = preposition_given_scene(stats, p, s, prepositions) if use_corpus else 1.0 / len(prepositions)
            final.append((score * pp, s, p, state))
    score, s, p, (n1, n2, v) = max(final, key=lambda f: (f[0], f[1] == min(scenes), -prepositions.index(f[2])))
    return Quadruplet(n1, n2, v, s, p, score)


def _key(item):
    label = item[0]
    return (label is None, str(label))


def _scene_belief(belief: Belief | None, scenes: Sequence[str]) -> dict[str, float]:
    if belief is None:
        return {s: 1.0 / len(scenes) for s in scenes}
    given = {canonical(k): v for k, v in belief.p.items()}
    unknown = sorted(set(given) - set(scenes))
    if unknown:
        raise LanguageError(f"unknown scene label(s) {unknown} (known: {', '.join(scenes)})")
    total = sum(given.values())
    return {s: given.get(s, 0.0) / total for s in scenes}


# -- realisation -----------------------------------------------------------------------------
_VOWELS = "aeiou"


def gerund(verb: str) -> str:
    """English -ing form: ``cut`` → ``cutting``, ``slice`` → ``slicing``, ``peel`` → ``peeling``."""
    v = verb.lower()
    if v.endswith("ie"):
        return v[:-2] + "ying"
    if v.endswith(("ee", "ye", "oe")) or v == "be":
        return v + "ing"
    if v.endswith("e") and len(v) > 2:
        return v[:-1] + "ing"
    syllables = len(re.findall(r"[aeiouy]+", v))
    cvc = (len(v) >= 3 and v[-1] not in _VOWELS + "wxy" and v[-2] in _VOWELS and v[-3] not in _VOWELS)
    if cvc and (syllables == 1 or v.endswith(("fer", "mit", "pel", "gin", "cur"))):
        return v + v[-1] + "ing"
    return v + "ing"


def _indefinite(word: str) -> str:
    return ("an " if word[:1] in _VOWELS else "a ") + word


def _np(noun: str, confidence: float, stats: LanguageStats, definite: float) -> str:
    word = stats.display("object", noun)
    return f"the {word}" if confidence >= definite else _indefinite(word)


def realise(q: Quadruplet, scene: Scene, stats: LanguageStats, threshold: float = 0.25,
            definite: float = 0.6) -> str:
    """NP-VP-PP sentence for ``q`` (scene-only when neither object reaches ``threshold``)."""
    conf = lambda belief, noun: sum(p for k, p in (belief.p.items() if belief else ()) if canonical(k) == noun)
    place = f"{q.preposition} the {stats.display('scene', q.scene)}"
    objects = [(n, conf(b, n)) for n, b in ((q.patient, scene.patient), (q.tool, scene.tool)) if n is not None]
    if not objects or all(c < threshold for _, c in objects) or q.verb is None:
        return f"This is {_indefinite(stats.display('scene', q.scene))}."
    words = ["A person is", gerund(q.verb)]
    if q.patient is not None:
        words.append(_np(q.patient, conf(scene.patient, q.patient), stats, definite))
    if q.tool is not None:
        words += ["with" if q.patient is not None else "", _np(q.tool, conf(scene.tool, q.tool), stats, definite)]
    words.append(place)
    return " ".join(w for w in words if w) + "."


def describe(scene: Scene, stats: LanguageStats, *, use_corpus: bool = True, threshold: float = 0.25,
             actions: Sequence[str] = ACTIONS) -> Description:
    """Decode and realise one scene."""
    q = viterbi(scene, stats, actions, use_corpus=use_corpus, threshold=threshold)
    return Description(scene.id, realise(q, scene, stats, threshold), q)


# -- inputs ----------------------------------------------------------------------------------
def from_visual_sentence(vs: VisualSentence, scene: Belief | None = None) -> Scene:
    """Left-hand object = tool, right-hand object = patient (SPEC §3)."""
    uniform = len(set(vs.action.p.values())) == 1
    return Scene(vs.left_object, vs.right_object, None if uniform else vs.action, scene, vs.id)


def from_command(cmd: Command) -> Scene | None:
    """``Cut(Knife, Tomato)`` → a certain scene; Grasp/Ungrasp commands describe nothing."""
    if cmd.action in ("Grasp", "Ungrasp") or len(cmd.args) != 2:
        return None
    return Scene(Belief({cmd.args[0]: 1.0}), Belief({cmd.args[1]: 1.0}), Belief({cmd.action.lower(): 1.0}), None,
                 str(cmd))


def read_scenes(path: str | Path) -> list[Scene]:
    """Visual-sentence JSONL (with an optional ``scene`` belief per line) or command lines."""
    text, source = read_text(path), str(path)
    scenes: list[Scene] = []
    for lineno, line in enumerate(text.splitlines(), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        try:
            if line.startswith("{"):
                record = json.loads(line)
                scene_belief = record.pop("scene", None)
                vs = VisualSentence.model_validate({"type": "visual_sentence", **record})
                scenes.append(from_visual_sentence(vs, Belief(scene_belief) if scene_belief else None))
            else:
                for part in re.split(r"\)\s*[,;]?\s*", line):
                    if part.strip():
                        s = from_command(Command.parse(part.strip() + ")"))
                        if s is not None:
                            scenes.append(s)
        except MirrorError as exc:
            raise LanguageError(exc.message, source=source, line=lineno) from None
        except ValueError as exc:
            raise LanguageError(f"not a visual sentence or command: {exc}", source=source, line=lineno) from None
    if not scenes:
        raise LanguageError("nothing to describe (no visual sentences or action commands)", source=source)
    return scenes


# -- evaluation ------------------------------------------------------------------------------
def _tokens(text: str) -> list[str]:
    return re.findall(r"[a-z0-9]+", text.lower())


def rouge1(candidate: str, reference: str) -> tuple[float, float, float]:
    """ROUGE-1 (precision, recall, F1): unigram overlap, lower-cased, no stemming."""
    c, r = Counter(_tokens(candidate)), Counter(_tokens(reference))
    overlap = sum((c & r).values())
    p = overlap / max(sum(c.values()), 1)
    rec = overlap / max(sum(r.values()), 1)
    return p, rec, (2 * p * rec / (p + rec) if p + rec else 0.0)

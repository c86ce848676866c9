"""A complete third-party perception plugin: an annotation tool's frame log → Triplets.

The log has one event per line, ``<frame> <hand> picks|drops <object>`` or
``<frame> <tool> <verb>s <object>`` (``12 left picks knife``, ``40 knife cuts cucumber``).
"""
from __future__ import annotations

import re
from pathlib import Path

from reasoner.errors import PerceptionError
from reasoner.observations import Triplet

_LINE = re.compile(r"^(\d+)\s+(\w+)\s+(\w+?)s\s+(\w+)$")
_HANDS = {"left": "LeftHand", "right": "RightHand"}
_HAND_VERBS = {"pick": "Grasp", "drop": "Ungrasp"}


class FrameLog:
    name = "framelog"      # what `mirror observe framelog FILE` calls it
    api_version = 1        # the plugin protocol version this plugin speaks

    def observe(self, source, **options):
        if options:
            raise PerceptionError(f"framelog: unknown options {', '.join(sorted(options))}")
        path = Path(source)
        try:
            lines = path.read_text(encoding="utf-8").splitlines()
        except OSError as exc:
            raise PerceptionError(f"{path}: cannot read: {exc.strerror}") from None
        for lineno, line in enumerate(lines, 1):
            if not line.strip() or line.startswith("#"):
                continue
            m = _LINE.match(line.strip())
            if not m:
                raise PerceptionError("expected '<frame> <who> <verb>s <object>'", source=str(path), line=lineno)
            frame, who, verb, what = int(m[1]), m[2], m[3], m[4]
            if who in _HANDS:
                action = _HAND_VERBS.get(verb)
                if action is None:
                    raise PerceptionError(f"a hand can pick or drop, not {verb!r}", source=str(path), line=lineno)
                yield Triplet(subject=_HANDS[who], action=action, patient=what.capitalize(), start=frame, end=frame)
            else:
                yield Triplet(subject=who.capitalize(), action=verb.capitalize(), patient=what.capitalize(),
                              start=frame, end=frame)

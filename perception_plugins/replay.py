"""The ``replay`` perception plugin: replays recorded observation files.

Accepts triplet streams (``LeftHand Grasp Knife`` one per line, JSONL of Triplet, or CSV),
visual-sentence JSONL and mixed observation JSONL (records told apart by ``type``; a JSONL stream
is read as mixed whatever its first record: ``-o format=jsonl`` keeps it to triplets). Every record
is validated; the first bad one raises an error naming file, line and field.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Iterator

from reasoner.errors import PerceptionError
from reasoner.fileio import read_text
from reasoner.streams import read_observations, read_visual_sentences, triplets_from_text


class ReplayPlugin:
    name = "replay"
    api_version = 1

    def observe(self, source: Any, format: str | None = None, **options: Any) -> Iterator[Any]:
        """Yield the observations recorded in ``source`` (a path). ``format``: text|jsonl|csv|visual|mixed."""
        if options:
            raise PerceptionError(f"replay: unknown options {', '.join(sorted(options))} (known: format)")
        path = Path(source)
        text = read_text(path)
        fmt = format or self._sniff(text)
        if fmt == "visual":
            yield from read_visual_sentences(path)
        elif fmt == "mixed":
            yield from read_observations(path)
        elif fmt in ("text", "jsonl", "csv"):
            yield from triplets_from_text(text, source=str(path), fmt=fmt)
        else:
            raise PerceptionError(f"replay: unknown format {fmt!r} (text, jsonl, csv, visual, mixed)")

    @staticmethod
    def _sniff(text: str) -> str:
        for line in text.splitlines():
            s = line.strip()
            if not s or s.startswith("#"):
                continue
            if s.startswith("{"):
                try:
                    record = json.loads(s)
                except (json.JSONDecodeError, RecursionError):
                    return "jsonl"  # the reader reports the bad line
                if isinstance(record, dict) and "type" not in record and "left_grasp" in record:
                    return "visual"
                # JSON records are read as a mixed stream whatever the first one is: a record
                # without ``type`` is a triplet (or, with ``left_grasp``, a visual sentence), so a
                # triplet first and a consequence after is as valid as the other order
                return "mixed" if isinstance(record, dict) else "jsonl"
            return "csv" if "," in s else "text"
        return "text"

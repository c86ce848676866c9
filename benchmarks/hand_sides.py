"""Side accuracy of ``mirror hands`` (issue 23: "handedness from MediaPipe assumes a mirrored image: handle it"):
is each found hand's side (the person's left or right) the labelled one?

    python benchmarks/hand_sides.py [--data ../shared/realdata] [--labels benchmarks/realdata_sides.tsv]
                                    [--records FILE.json] [--sets dev h1 h2]

Labels: ``benchmarks/realdata_sides.tsv`` (file, the hand's approximate centre x, y in pixels, side, confidence,
note; labelled by eye, see its header). Each found hand (the default detector, ``realhands.detect``) is matched
to the nearest labelled hand of its photograph whose centre lies within ``MATCH`` × the hand's size of its box's
centre (each label used once, nearest pairs first); a found hand with no label near it is not scored. Prints per
set and confidence: hands matched, sides right, and the labelled hands no found hand matched. ``--records``:
the detections written by ``benchmarks/hands_sets.py --out`` instead of running the detector.
"""
from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

from hands_sets import DEFAULT_DATA, SETS, hand_record, set_items

LABELS = HERE / "realdata_sides.tsv"
#: a found hand is a labelled one when the label's centre lies within this many times the hand's size of its box
MATCH = 0.75
SIDES = {"left": "LeftHand", "right": "RightHand"}


def read_sides(path: Path) -> dict[str, list[dict]]:
    """file → [{x, y, side (a ``Hand`` value), confidence, note}] of the side label file."""
    from reasoner.errors import PerceptionError
    from reasoner.fileio import read_text
    lines = [(n, line) for n, line in enumerate(read_text(path).splitlines(), start=1)
             if line.strip() and not line.startswith("#")]
    out: dict[str, list[dict]] = {}
    for k, row in enumerate(csv.DictReader((line for _, line in lines), delimiter="\t"), start=1):
        where = lines[min(k, len(lines) - 1)][0]
        try:
            x, y = float(row["x"]), float(row["y"])
            side = SIDES[row["side"].strip().lower()]
        except (KeyError, TypeError, ValueError):
            raise PerceptionError("need numeric x, y and side left or right", source=str(path), line=where) from None
        if row.get("confidence") not in ("high", "medium", "low"):
            raise PerceptionError(f"confidence must be high, medium or low, not {row.get('confidence')!r}",
                                  source=str(path), line=where)
        out.setdefault(row["file"], []).append({"x": x, "y": y, "side": side, "confidence": row["confidence"],
                                                "note": row.get("note", "")})
    return out


def match(hands: list[dict], labels: list[dict]) -> list[tuple[dict, dict]]:
    """(found hand record, label) pairs: nearest first, each used once, within ``MATCH`` × the hand's size."""
    pairs = []
    for i, h in enumerate(hands):
        x0, y0, x1, y1 = h["box"]
        cx, cy, size = (x0 + x1) / 2.0, (y0 + y1) / 2.0, max(x1 - x0, y1 - y0, 1)
        for j, lab in enumerate(labels):
            d = ((lab["x"] - cx) ** 2 + (lab["y"] - cy) ** 2) ** 0.5
            if d <= MATCH * size:
                pairs.append((d, i, j))
    used_h, used_l, out = set(), set(), []
    for _, i, j in sorted(pairs):
        if i not in used_h and j not in used_l:
            used_h.add(i)
            used_l.add(j)
            out.append((hands[i], labels[j]))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=DEFAULT_DATA)
    ap.add_argument("--labels", type=Path, default=LABELS)
    ap.add_argument("--records", type=Path, help="detections of benchmarks/hands_sets.py --out")
    ap.add_argument("--sets", nargs="*", choices=sorted(SETS), default=sorted(SETS))
    ap.add_argument("--list", action="store_true", help="print every matched hand")
    args = ap.parse_args()
    sides = read_sides(args.labels)
    records = json.loads(Path(args.records).read_text()) if args.records else None
    detector = None
    print(f"{'set':4s} {'confidence':10s} {'labelled':>8s} {'matched':>7s} {'side right':>14s}")
    for name in args.sets:
        tally = {c: [0, 0, 0] for c in ("high", "medium", "low")}
        for label, path in set_items(args.data, name):
            labels = sides.get(label.file, [])
            if not labels:
                continue
            key = f"{name}:{label.file}"
            if records is not None and key in records:
                hands = records[key]["hands"]
            else:
                from perception_plugins.realhands import DEFAULT_PASSES, HandDetector
                from perception_plugins.realhands.images import read_image
                detector = detector or HandDetector(DEFAULT_PASSES)
                hands = [hand_record(h) for h in detector.detect(read_image(path))]
            for lab in labels:
                tally[lab["confidence"]][0] += 1
            for h, lab in match(hands, labels):
                t = tally[lab["confidence"]]
                t[1] += 1
                t[2] += h["side"] == lab["side"]
                if args.list:
                    print(f"  {'ok   ' if h['side'] == lab['side'] else 'WRONG'} {label.file} {lab['x']:.0f},{lab['y']:.0f} "
                          f"label {lab['side']} found {h['side']} ({h['view']}, {h.get('side_from', '?')})")
        rows = list(tally.items()) + [("high+medium", [a + b for a, b in zip(tally["high"], tally["medium"])])]
        for conf, (n, m, ok) in rows:
            if n:
                print(f"{name:4s} {conf:10s} {n:8d} {m:7d} {ok:>5d}/{m:<3d} {100 * ok / max(m, 1):5.1f}%")
    return 0


if __name__ == "__main__":
    sys.exit(main())

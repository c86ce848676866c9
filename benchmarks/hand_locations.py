"""Hand recall and precision by location (issue 23): is each found hand at a labelled hand? The count match of
``realhands.evaluate`` (and of ``benchmarks/hands_sets.py``) cannot see where a hand is: a face found as a hand and a
missed hand cancel out. This scores the same detections against labelled hand centres.

    python benchmarks/hand_locations.py --records FILE.json [--sets dev h1 h2 h3] [--list]

Centres: ``benchmarks/realdata_hand_xy.tsv`` (set, file, x, y, note: every counted hand of each photograph listed
there, labelled by eye) and, for a photograph not listed there, the hands of ``benchmarks/realdata_sides.tsv`` (all
the development photographs' hands; some held-out ones). A photograph is scored only when its centres are as many as
its label file's ``n_hands`` (a photograph labelled with no hand needs none); the others are counted as not
labelled. Matching is ``hand_sides.match``'s: nearest pairs first, each used once, a centre within ``MATCH`` × the
found hand's size of its box's centre. Prints per set (and per source with ``--by-source``): photographs scored, hands
labelled, found hands at a labelled hand, found hands at none (false by location), recall and precision by
location, and the count match's figures on the same photographs. ``--records``: the detections written by
``benchmarks/hands_sets.py --out``.

Figures (12:51 UTC, detector of d686f59 against that of 6450371, the same MediaPipe calls, ``hands_sets.py --cache``;
147 of the 153 seen photographs, 299 hands): by location, development 43/52 at a hand (82.7 %), 2 false, both
commits (the count match: 45/52, 0 false); held-out 1 46 → 47 of 53, 6 → 4 false (count match 46 → 47, 6 → 4);
held-out 2 44 → 45 of 70, 2 false (count match 46 → 47 of 70, 0 false); held-out 3 102 of 124, 13 → 7 false (count
match 105 of 124, 10 → 4 false). The count match overstates recall by 2-3 hands a set and hides 2-3 false hands a set
(a face, a sleeve or a foot taken for a hand where a labelled hand was missed).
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

from hand_sides import LABELS as SIDE_LABELS
from hand_sides import match, read_sides
from hands_sets import DEFAULT_DATA, SETS, set_items

CENTRES = HERE / "realdata_hand_xy.tsv"


def read_centres(path: Path) -> dict[tuple[str, str], list[dict]]:
    """(set, file) → [{x, y, note}] of the centre file (``PerceptionError`` naming the line for a bad row)."""
    from reasoner.errors import PerceptionError
    from reasoner.fileio import read_text
    lines = [(n, line) for n, line in enumerate(read_text(path).splitlines(), start=1)
             if line.strip() and not line.startswith("#")]
    out: dict[tuple[str, str], list[dict]] = {}
    for k, row in enumerate(csv.DictReader((line for _, line in lines), delimiter="\t"), start=1):
        where = lines[min(k, len(lines) - 1)][0]
        if row.get("set") not in SETS:
            raise PerceptionError(f"set must be one of {', '.join(sorted(SETS))}, not {row.get('set')!r}",
                                  source=str(path), line=where)
        try:
            x, y = float(row["x"]), float(row["y"])
        except (KeyError, TypeError, ValueError):
            raise PerceptionError("need numeric x and y", source=str(path), line=where) from None
        out.setdefault((row["set"], row["file"]), []).append({"x": x, "y": y, "note": row.get("note", "")})
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=DEFAULT_DATA)
    ap.add_argument("--records", type=Path, required=True, help="detections of benchmarks/hands_sets.py --out")
    ap.add_argument("--centres", type=Path, default=CENTRES)
    ap.add_argument("--sides", type=Path, default=SIDE_LABELS)
    ap.add_argument("--sets", nargs="*", choices=sorted(SETS), default=sorted(SETS))
    ap.add_argument("--by-source", action="store_true", help="also a row per source repository")
    ap.add_argument("--list", action="store_true", help="print every false and missed hand")
    args = ap.parse_args()
    centres, sides = read_centres(args.centres), read_sides(args.sides)
    records = json.loads(Path(args.records).read_text())
    print(f"{'set':4s} {'source':40s} {'photos':>11s} {'hands':>5s} {'found':>5s} {'at a hand':>9s} {'false':>5s} "
          f"{'recall':>7s} {'precision':>9s} | {'count match: recall':>19s} {'false':>5s}")
    for name in args.sets:
        per: dict[str, list[int]] = {}
        for label, _ in set_items(args.data, name):
            key = f"{name}:{label.file}"
            if key not in records:
                continue
            labs = centres.get((name, label.file), sides.get(label.file, []))
            p = per.setdefault(label.source, [0, 0, 0, 0, 0, 0, 0])
            p[1] += 1
            if len(labs) != label.hands:
                continue
            hands = records[key]["hands"]
            pairs = match(hands, labs)
            p[0] += 1
            p[2] += label.hands
            p[3] += len(hands)
            p[4] += len(pairs)
            p[5] += min(len(hands), label.hands)
            p[6] += max(len(hands) - label.hands, 0)
            if args.list:
                found = {id(h) for h, _ in pairs}
                hit = {id(lab) for _, lab in pairs}
                for h in hands:
                    if id(h) not in found:
                        print(f"  false {key} {h['view']} box {h['box']} score {h['score']}")
                for lab in labs:
                    if id(lab) not in hit:
                        print(f"  miss  {key} {lab['x']:.0f},{lab['y']:.0f} {lab['note']}")
        rows = (sorted(per.items()) if args.by_source else []) + [
            ("ALL", [sum(v[i] for v in per.values()) for i in range(7)])]
        for source, (n, total, labelled, found, at, tp, false) in rows:
            rec = f"{100 * at / labelled:5.1f}%" if labelled else "  n/a"
            prec = f"{100 * at / found:5.1f}%" if found else "  n/a"
            crec = f"{tp}/{labelled} {100 * tp / labelled:5.1f}%" if labelled else "n/a"
            print(f"{name:4s} {source[:40]:40s} {f'{n} of {total}':>11s} {labelled:5d} {found:5d} {at:9d} "
                  f"{found - at:5d} {rec:>7s} {prec:>9s} | {crec:>19s} {false:5d}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""``mirror hands IMAGE... [--json] [--draw DIR]``: hands, keypoints, holding and grasp type in
photographs (MediaPipe's landmarker on several views; see ``perception_plugins.realhands``).

Every path is checked (exists, a readable image header, size limits) before any result is printed.
One image: a bad one is one error line naming it (exit 2) and nothing on stdout. Several: each image
that cannot be read (checked up front, or failing to decode later) is one ``mirror: warning:`` line on
stderr naming it and why (the message the single-image error gives), said in its turn among the images'
output, as every warning about an image comes with that image's result; the others are read, and the exit
status is 2 when any image failed, 0 when all were read. A bad ``--draw`` folder is an error before
anything is read. Holding and power/precision come from the model learnt on real photographs by default
(``--grasp-from learnt``: ``realhands.learnt``; see ``perception_plugins.realhands``). ``--draw`` labels end
in ``L`` when they came from the learnt model, ``A`` from the appearance, ``P`` when the holding came from
the person and the thumb, ``G`` when it is the generated-hands classifier's. ``--json`` prints one JSON
object per image and line: ``{"image": PATH, "hands": [{"side", "box", "keypoints", "holding",
"p_holding", "holding_from", "grasp", "p", ...}]}`` (``grasp`` a code of PoS PoL PoP PrS PrL Rest, ``p``
its belief; ``holding_from`` ``"learnt"`` when the learnt model answered, ``"appearance"`` when the crop's
model answered, ``"person+thumb"`` when the holding model on the person around the hand and
the thumb's flexion answered, ``"generated"`` when a cue could not be measured and the generated-hands
classifier's holding stands (no better than always "not holding" on real photographs), null without a
grasp). The text output says the same after each hand's holding.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

from . import CLI_GRASP_FROM, GRASP_FROM

__all__ = ["draw_hands", "label_origin", "register"]


def register(subparsers) -> None:
    p = subparsers.add_parser("hands", help="find hands in photographs: keypoints, holding, grasp type",
                              description="Find hands in photographs with MediaPipe's pretrained hand landmarker "
                                          "(run on the whole image and on overlapping windows, its keypoint model alone on "
                                          "turned crops, again around each found hand for one hidden behind it, and MediaPipe Pose "
                                          "(whole image and corner windows) for hands at the wrists it sees; --all-views adds "
                                          "more) "
                                          "and say for each hand its side, box, 21 keypoints, whether it holds "
                                          "something and its grasp type (PoS PoL PoP PrS PrL Rest). With several "
                                          "images, one that cannot be read is a warning line naming it, the others "
                                          "are read, and the exit status is 2; with one, it is an error.")
    p.add_argument("images", nargs="+", metavar="IMAGE", help="image files (PNG, JPEG, WebP, GIF, BMP, TIFF, PNM, JPEG 2000, AVIF: what OpenCV reads)")
    p.add_argument("--json", action="store_true", help="one JSON object per image and line")
    p.add_argument("--draw", metavar="DIR", help="write each image with its hands drawn to DIR/<name>.hands.png "
                                                 "(label: side, grasp, p, holding, and where the holding came "
                                                 "from: L learnt, A appearance, P person and thumb, G generated-hands "
                                                 "classifier)")
    p.add_argument("--mediapipe-only", action="store_true",
                   help="run MediaPipe on the whole image only (no extra views: faster, finds fewer hands; "
                        "no body pose either, so each hand's side is MediaPipe's handedness alone, "
                        "which the pose otherwise corrects when unsure)")
    p.add_argument("--all-views", action="store_true",
                   help="also the whole image rotated, zoomed out and downscaled and skin regions for the "
                        "palm detector, and everything again on the mirrored image (about 3× slower; on the "
                        "project's 28 real development photographs: 46 of 52 hands with 2 false, against 45 "
                        "with none by default)")
    p.add_argument("--grasp-from", choices=GRASP_FROM, default=CLI_GRASP_FROM,
                   help="where each hand's grasp type and holding come from: 'learnt' (default; logistic "
                        "regressions fitted on the project's labelled real photographs, on the crop model's and "
                        "the keypoint classifier's answers), 'appearance' (the "
                        "HoG + bag-of-words + SVM model on the hand's crop, trained on rendered hands), "
                        "'keypoints' (the 21 keypoints' classifier trained on generated hands, holding from "
                        "the person around the hand and the thumb), 'appearance+person' (type from the "
                        "crop, holding from the person and the thumb)")
    p.set_defaults(func=_run)


def _run(args) -> int:
    from reasoner.cli import warning_line
    from reasoner.errors import MirrorError, PerceptionError

    from . import DEFAULT_PASSES, MEDIAPIPE_ALONE, PASSES, HandDetector, read_hands
    from .images import check_image_path, read_photo
    batch = len(args.images) > 1
    failed = 0

    def unreadable(exc: MirrorError) -> None:
        nonlocal failed
        if not batch:
            raise exc
        failed += 1
        print(warning_line(exc), end="", file=sys.stderr, flush=True)

    refused = {}     # index -> why that image cannot be read (said in its turn, with the others' warnings)
    for i, path in enumerate(args.images):
        try:
            check_image_path(path, reducible=True)
        except MirrorError as exc:
            if not batch:
                raise
            refused[i] = exc
    out_dir = None
    if args.draw:
        out_dir = Path(args.draw)
        if out_dir.exists() and not out_dir.is_dir():
            raise PerceptionError("--draw: not a folder", source=str(out_dir))
        try:
            out_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise PerceptionError(f"--draw: cannot create the folder: {exc.strerror}", source=str(out_dir)) from None
    detector = None     # loaded for the first image that can be read
    names: dict[str, int] = {}
    for i, path in enumerate(args.images):
        if i in refused:
            unreadable(refused[i])
            continue
        if detector is None:
            detector = HandDetector(MEDIAPIPE_ALONE if args.mediapipe_only else PASSES if args.all_views
                                    else DEFAULT_PASSES)
        try:
            image, scale = read_photo(path)
        except MirrorError as exc:
            unreadable(exc)
            continue
        found = read_hands(image, detector, grasp_from=args.grasp_from)
        readings = found if scale == (1.0, 1.0) else tuple(r.scaled(*scale) for r in found)
        if args.json:
            print(json.dumps({"image": str(path), "hands": [r.to_json() for r in readings]}), flush=True)
        else:
            print(f"{path}: {len(readings)} hand{'s' if len(readings) != 1 else ''}")
            for r in readings:
                g = r.grasp
                what = (f"{'holding' if g.holding else 'not holding'} (p {g.p_holding:.2f}, "
                        f"{_FROM_TEXT[r.holding_from]}), grasp {g.grasp} (p {g.p:.2f})") if g else ("placed by the body pose, no keypoints"
                                                      if r.hand.keypoints is None else "keypoints unusable")
                print(f"  {r.hand.side.value:9s} box {list(r.hand.box)}  {what}")
            sys.stdout.flush()
        if out_dir is not None:
            stem = Path(path).stem
            n = names.get(stem, 0)
            names[stem] = n + 1
            # drawn on the image as decoded (a large JPEG: smaller than the original)
            draw_hands(image, found, out_dir / (f"{stem}.hands.png" if n == 0 else f"{stem}.{n}.hands.png"))
    return 2 if failed else 0


_FROM_TEXT = {"person+thumb": "from the person and the thumb",
              "generated": "from the generated-hands classifier: person or thumb not measurable",
              "appearance": "from the hand's appearance (HoG on its crop)",
              "learnt": "from the model learnt on real photographs"}
_FROM_MARK = {"person+thumb": "P", "generated": "G", "appearance": "A", "learnt": "L"}   # --draw's label: where the holding came from

_BONES = ((0, 1), (1, 2), (2, 3), (3, 4), (0, 5), (5, 6), (6, 7), (7, 8), (5, 9), (9, 10), (10, 11), (11, 12),
          (9, 13), (13, 14), (14, 15), (15, 16), (13, 17), (0, 17), (17, 18), (18, 19), (19, 20))


def label_origin(box, text_size, image_size) -> tuple[int, int]:
    """Where ``draw_hands`` puts a hand's label (the text's bottom-left corner): above its box, or
    below it when there is no room above, moved left as far as needed to stay in the image (a hand
    at the right edge had its label cut off), never left of the image's edge."""
    x0, y0, _, y1 = box
    (tw, th), (w, h) = text_size, image_size
    ty = y0 - 4 if y0 - th - 4 >= 0 else min(y1 + th + 4, h - 3)
    return max(0, min(x0, w - tw - 3)), max(th + 2, ty)


def draw_hands(image, readings, path) -> Path:
    """Write ``image`` with each hand's box, skeleton and label drawn (PNG, atomically)."""
    import cv2
    import numpy as np

    from reasoner.errors import PerceptionError
    from reasoner.fileio import atomic_write
    canvas = image.copy()
    h, w = canvas.shape[:2]
    thick = max(1, round(max(h, w) / 400))
    for r in readings:
        colour = (255, 128, 0) if r.hand.side.value == "LeftHand" else (0, 128, 255)
        x0, y0, x1, y1 = r.hand.box
        cv2.rectangle(canvas, (x0, y0), (x1, y1), colour, thick)
        if r.hand.keypoints is not None:
            pts = np.round(r.hand.keypoints[:, :2]).astype(int)
            for a, b in _BONES:
                cv2.line(canvas, tuple(map(int, pts[a])), tuple(map(int, pts[b])), (0, 255, 0), thick)
            for x, y in pts:
                cv2.circle(canvas, (int(x), int(y)), thick + 1, (0, 0, 255), -1)
        g = r.grasp
        label = (f"{r.hand.side.short} {g.grasp} {g.p:.2f}{' holding' if g.holding else ''} "
                 f"{_FROM_MARK[r.holding_from]}") if g else r.hand.side.short
        scale = 0.4 * thick
        (tw, th), _ = cv2.getTextSize(label, cv2.FONT_HERSHEY_SIMPLEX, scale, thick)
        tx, ty = label_origin(r.hand.box, (tw, th), (w, h))
        cv2.rectangle(canvas, (tx, ty - th - 2), (tx + tw + 2, ty + 2), colour, -1)
        cv2.putText(canvas, label, (tx + 1, ty), cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 255, 255), thick, cv2.LINE_AA)
    ok, data = cv2.imencode(".png", canvas)
    if not ok:
        raise PerceptionError("cannot encode the drawing as PNG", source=str(path))
    return atomic_write(path, data.tobytes())

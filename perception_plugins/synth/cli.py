"""``mirror synth``: render synthetic manipulation scenes with ground truth."""
from __future__ import annotations

import json
import re
from pathlib import Path

from reasoner.cli import did_you_mean
from reasoner.errors import PerceptionError

__all__ = ["register"]

_SIZE = re.compile(r"^(\d+)[x×](\d+)$")


def register(subparsers) -> None:
    p = subparsers.add_parser("synth", help="render synthetic manipulation videos with ground truth",
                              description="Render a scene (divide, assemble, transfer, deform, create, consume, "
                                          "kitchen, or 'all' for the six consequence kinds) as a video plus "
                                          "<name>.json ground truth.")
    p.add_argument("kind", help="scene kind, or 'all'")
    p.add_argument("output", help="video path (.avi/.mp4/.mkv, or a path without a suffix: a folder for PNGs); "
                                     "with --count or 'all': a folder")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--count", type=int, default=1, help="videos per kind, seeds seed..seed+count-1")
    p.add_argument("--size", default="320x240", help="WIDTHxHEIGHT (default 320x240)")
    p.add_argument("--frames", type=int, default=None, help="length (default 60; kitchen 120)")
    p.add_argument("--fps", type=float, default=30.0)
    p.add_argument("--noise", type=float, default=None, help="noise σ (default: drawn per seed in [2, 6])")
    p.add_argument("--drift", type=float, default=None, help="lighting drift (default: drawn in [0.02, 0.08])")
    p.add_argument("--no-occlusion", action="store_true", help="draw hands under the objects")
    p.add_argument("--masks", action="store_true", help="also write <name>.masks.npz")
    p.add_argument("--json", action="store_true", help="print the ground truth files written as JSON")
    p.set_defaults(func=_run)


def _run(args) -> int:
    from ..video import VIDEO_FOURCC
    from . import SCENE_KINDS, write_scene
    from .scenes import SceneOptions
    m = _SIZE.match(args.size)
    if not m:
        raise PerceptionError(f"synth: --size must be WIDTHxHEIGHT, got {args.size!r}")
    w, h = int(m.group(1)), int(m.group(2))
    if args.count < 1:
        raise PerceptionError(f"synth: --count must be ≥ 1, got {args.count}")
    kinds = [k for k in SCENE_KINDS if k != "kitchen"] if args.kind == "all" else [args.kind]
    for k in kinds:
        if k not in SCENE_KINDS:
            close = did_you_mean(k, [*SCENE_KINDS, "all"])
            raise PerceptionError(f"synth: unknown scene kind {k!r}{f'; {close}' if close else ''} "
                                  f"(known: {', '.join(SCENE_KINDS)}, all)")
    # every option checked before anything is written (--frames 0 is refused, not the default)
    SceneOptions(width=w, height=h, frames=60 if args.frames is None else args.frames, fps=args.fps,
                 noise=args.noise, drift=args.drift)
    out = Path(args.output)
    many = args.count > 1 or len(kinds) > 1
    if not many and out.suffix and out.suffix.lower() not in VIDEO_FOURCC and not out.is_dir():
        # a typo (k.mp5) would otherwise become a folder of PNG frames named like a video
        raise PerceptionError(f"unknown video suffix {out.suffix} ({', '.join(VIDEO_FOURCC)}; a path "
                              "without a suffix is a folder of PNG frames)", source=str(out))
    if many:
        out.mkdir(parents=True, exist_ok=True)
    written = []
    for k in kinds:
        for seed in range(args.seed, args.seed + args.count):
            path = out / f"{k}_{seed:03d}.avi" if many else out
            frames = args.frames if args.frames is not None else (120 if k == "kitchen" else 60)
            truth = write_scene(path, k, seed, write_masks=args.masks, width=w, height=h, frames=frames,
                                fps=args.fps, noise=args.noise, drift=args.drift, occlusion=not args.no_occlusion)
            written.append({"video": str(path), "truth": str(path.with_name(path.stem + ".json")),
                            "kind": k, "seed": seed, "events": len(truth.events)})
    if args.json:
        print(json.dumps(written, indent=1))
    else:
        for w_ in written:
            print(f"{w_['video']}  ({w_['kind']}, seed {w_['seed']}, {w_['events']} events) -> {w_['truth']}")
    return 0

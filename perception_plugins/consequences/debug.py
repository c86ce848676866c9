"""Debug output of the consequence pipeline: overlay frames (segments, tracked points, fixations)
and a timeline of the measures (segment count, contour proximity, appearance change, speed,
detections), in the manner of the thesis's figures."""
from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from reasoner.errors import PerceptionError

from .detector import KINDS

__all__ = ["overlay", "plot_timeline", "write_debug"]

_COLOURS = [(0, 0, 255), (255, 80, 0), (0, 200, 255), (255, 0, 255), (0, 255, 0), (255, 255, 0), (128, 0, 255)]


def overlay(image: np.ndarray, track_frame) -> np.ndarray:
    """The frame with each segment's contour and id, its tracked points and the fixations."""
    img = image.copy()
    for o in track_frame.objects:
        colour = _COLOURS[int(o.id[1:]) % len(_COLOURS)]
        cs, _ = cv2.findContours(o.mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
        cv2.drawContours(img, cs, -1, colour, 1)
        pts = track_frame.samples.get(o.id)
        if pts is not None:
            for x, y in pts[::5]:
                img[int(np.clip(y, 0, img.shape[0] - 1)), int(np.clip(x, 0, img.shape[1] - 1))] = colour
        cv2.putText(img, o.id, (int(o.centroid[0]), int(o.centroid[1])), cv2.FONT_HERSHEY_SIMPLEX, 0.4,
                    (255, 255, 255), 1, cv2.LINE_AA)
    for f in track_frame.fixations:
        cv2.drawMarker(img, (f.x, f.y), (0, 255, 255), cv2.MARKER_CROSS, 6, 1)
    return img


def plot_timeline(path: Path, result, config) -> Path:
    """A PNG of the per-frame measures and the detected consequences."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ms = result.measures
    t = [m.index for m in ms]
    fig, axes = plt.subplots(5, 1, figsize=(9, 9), sharex=True)
    axes[0].step(t, [m.objects for m in ms], where="post")
    axes[0].set_ylabel("segments")
    axes[1].plot(t, [max(m.proximity.values(), default=0.0) for m in ms])
    axes[1].axhline(config.assemble, ls="--", c="grey")
    axes[1].set_ylabel("contour\nproximity")
    axes[2].plot(t, [max(m.appearance.values(), default=np.nan) for m in ms])
    axes[2].axhline(config.deform, ls="--", c="grey")
    axes[2].set_ylabel("appearance\nchange")
    axes[3].plot(t, [max(m.speed.values(), default=np.nan) for m in ms])
    axes[3].axhline(config.transfer, ls="--", c="grey")
    axes[3].set_ylabel("speed")
    for c in result.consequences:
        row = KINDS.index(c.kind.value)
        axes[4].plot([c.start, c.end + 0.8], [row, row], lw=6)
    axes[4].set_yticks(range(len(KINDS)), KINDS)
    axes[4].set_ylabel("detections")
    axes[4].set_xlabel("frame")
    for ax in axes[1:4]:
        ax.set_ylim(-0.05, 1.05)
    fig.tight_layout()
    tmp = path.with_name(f".{path.stem}.tmp.png")
    fig.savefig(tmp, dpi=90)
    plt.close(fig)
    tmp.replace(path)
    return path


def write_debug(folder: Path, images, result, config) -> None:
    """``folder/frame_00000.png`` ... overlays and ``folder/timeline.png``."""
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise PerceptionError(f"cannot create debug folder: {exc.strerror or exc}", source=str(folder)) from None
    for img, tf in zip(images, result.track_frames):
        if not cv2.imwrite(str(folder / f"frame_{tf.index:05d}.png"), overlay(img, tf)):
            raise PerceptionError("cannot write overlay frame", source=str(folder))
    plot_timeline(folder / "timeline.png", result, config)

"""Drawing primitives of the synthetic scenes: a textured table, textured sprites, hand blobs,
sensor noise and lighting drift. Everything is seeded; sizes scale with the frame."""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

__all__ = ["Sprite", "table", "textured", "ellipse_sprite", "rect_sprite", "hand_mask", "compose",
           "SKIN_BGR"]

SKIN_BGR = (150, 170, 228)


@dataclass(frozen=True, eq=False)
class Sprite:
    """A textured shape: ``image`` (h×w×3 uint8) shown where ``alpha`` (h×w bool) is set."""
    image: np.ndarray
    alpha: np.ndarray

    def split(self, column: int) -> tuple["Sprite", "Sprite"]:
        """The left and right part at ``column`` (both keep the full tile; alpha is cut)."""
        a, b = self.alpha.copy(), self.alpha.copy()
        a[:, column:] = False
        b[:, :column] = False
        return Sprite(self.image, a), Sprite(self.image, b)


def _noise(rng: np.random.Generator, h: int, w: int, scale: float) -> np.ndarray:
    """Smooth noise in [-1, 1] with feature size ``scale`` pixels."""
    small = rng.standard_normal((max(2, int(h / scale) + 2), max(2, int(w / scale) + 2))).astype(np.float32)
    big = cv2.resize(small, (w, h), interpolation=cv2.INTER_CUBIC)
    return np.clip(big / 2.0, -1.0, 1.0)


def table(rng: np.random.Generator, w: int, h: int, base=(112, 128, 140)) -> np.ndarray:
    """A low-saturation wooden table with grain (float32 BGR)."""
    grain = _noise(rng, h, w, max(4.0, w / 40.0))
    streaks = np.sin(np.linspace(0, 18 * np.pi, h, dtype=np.float32))[:, None] * 0.3
    img = np.empty((h, w, 3), np.float32)
    for c in range(3):
        img[:, :, c] = base[c] + 9.0 * grain + 5.0 * streaks
    return img


def textured(rng: np.random.Generator, h: int, w: int, colour, stripes: float = 0.0, spots: float = 0.0,
             contrast: float = 14.0) -> np.ndarray:
    """A colour tile with mottling, optional horizontal stripes and spots (float32 BGR)."""
    tex = _noise(rng, h, w, max(2.0, min(h, w) / 6.0)) * contrast
    img = np.empty((h, w, 3), np.float32)
    for c in range(3):
        img[:, :, c] = colour[c] + tex
    if stripes:
        s = (np.sin(np.arange(h, dtype=np.float32) * 2 * np.pi * stripes / max(h, 1)) > 0.6)[:, None, None]
        img = np.where(s, img * 0.72, img)
    if spots:
        n = int(spots * h * w / 40)
        ys, xs = rng.integers(0, h, n), rng.integers(0, w, n)
        img[ys, xs] *= 0.6
    return img


def ellipse_sprite(tile: np.ndarray, axes: tuple[float, float]) -> Sprite:
    """An ellipse with half-axes ``axes`` (x, y) centred on ``tile``."""
    h, w = tile.shape[:2]
    alpha = np.zeros((h, w), np.uint8)
    cv2.ellipse(alpha, (w // 2, h // 2), (max(1, int(axes[0])), max(1, int(axes[1]))), 0, 0, 360, 1, -1)
    return Sprite(np.clip(tile, 0, 255).astype(np.uint8), alpha.astype(bool))


def rect_sprite(tile: np.ndarray, half: tuple[float, float], radius: float = 0.0) -> Sprite:
    """A (rounded) rectangle with half-sizes ``half`` centred on ``tile``."""
    h, w = tile.shape[:2]
    alpha = np.zeros((h, w), np.uint8)
    cx, cy, hx, hy = w / 2, h / 2, half[0], half[1]
    r = int(min(radius, hx, hy))
    x0, x1, y0, y1 = int(cx - hx), int(cx + hx), int(cy - hy), int(cy + hy)
    cv2.rectangle(alpha, (x0 + r, y0), (x1 - r, y1), 1, -1)
    cv2.rectangle(alpha, (x0, y0 + r), (x1, y1 - r), 1, -1)
    if r:
        for px, py in ((x0 + r, y0 + r), (x1 - r, y0 + r), (x0 + r, y1 - r), (x1 - r, y1 - r)):
            cv2.circle(alpha, (px, py), r, 1, -1)
    return Sprite(np.clip(tile, 0, 255).astype(np.uint8), alpha.astype(bool))


def hand_mask(w: int, h: int, palm: tuple[float, float], size: float, grasp: str, side: str) -> np.ndarray:
    """A hand-like blob: palm ellipse, fingers shaped by the grasp, and an arm to the frame border.

    ``side`` "left" sends the arm to the bottom-left, "right" to the bottom-right. The fingers are
    open for rest, curled into a fist for power grasps and a two-finger pinch for precision ones.
    """
    m = np.zeros((h, w), np.uint8)
    px, py = palm
    s = size
    cv2.ellipse(m, (int(px), int(py)), (int(0.55 * s), int(0.45 * s)), 0, 0, 360, 1, -1)
    direction = -1.0 if side == "left" else 1.0
    ax, ay = px + direction * 2.5 * s, py + 3.0 * s
    cv2.line(m, (int(px), int(py)), (int(ax + direction * 3 * w), int(ay + 3 * h)), 1, max(2, int(0.55 * s)))
    fingers = np.linspace(-0.4, 0.4, 4)
    if grasp.startswith("power"):
        for f in fingers:
            cv2.circle(m, (int(px + f * s), int(py - 0.45 * s)), max(1, int(0.17 * s)), 1, -1)
    elif grasp.startswith("precision"):
        for f in (-0.15, 0.15):
            cv2.line(m, (int(px + f * s), int(py)), (int(px + 2.2 * f * s), int(py - 1.0 * s)), 1,
                     max(1, int(0.14 * s)))
    else:
        for f in fingers:
            cv2.line(m, (int(px + f * s), int(py)), (int(px + 1.3 * f * s), int(py - 1.1 * s)), 1,
                     max(1, int(0.13 * s)))
        cv2.line(m, (int(px - direction * 0.5 * s), int(py)), (int(px - direction * 1.0 * s), int(py - 0.4 * s)),
                 1, max(1, int(0.14 * s)))
    return m.astype(bool)


def paste(canvas: np.ndarray, masks_out: np.ndarray | None, sprite: Sprite, cx: float, cy: float) -> np.ndarray:
    """Draw ``sprite`` centred at (cx, cy) into ``canvas`` (float32, in place, clipped at the
    border); return the full-frame mask of the drawn pixels."""
    H, W = canvas.shape[:2]
    h, w = sprite.alpha.shape
    x0, y0 = int(round(cx - w / 2)), int(round(cy - h / 2))
    full = np.zeros((H, W), bool)
    sx0, sy0 = max(0, -x0), max(0, -y0)
    dx0, dy0 = max(0, x0), max(0, y0)
    dx1, dy1 = min(W, x0 + w), min(H, y0 + h)
    if dx1 <= dx0 or dy1 <= dy0:
        return full
    a = sprite.alpha[sy0:sy0 + dy1 - dy0, sx0:sx0 + dx1 - dx0]
    img = sprite.image[sy0:sy0 + dy1 - dy0, sx0:sx0 + dx1 - dx0]
    region = canvas[dy0:dy1, dx0:dx1]
    region[a] = img[a]
    full[dy0:dy1, dx0:dx1] = a
    return full


def compose(background: np.ndarray, layers, rng: np.random.Generator, t: float, noise: float,
            drift: float) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Render one frame: ``layers`` is a list of ``(name, sprite, cx, cy)`` or ``(name, mask, colour)``
    drawn in order (later ones occlude). Returns the uint8 BGR frame and each layer's visible mask.
    Lighting drift is a slow gain and a horizontal gradient; noise is Gaussian per pixel."""
    canvas = background.copy()
    visible: dict[str, np.ndarray] = {}
    for layer in layers:
        if len(layer) == 4:
            name, sprite, cx, cy = layer
            m = paste(canvas, None, sprite, cx, cy)
        else:
            name, m, colour = layer
            shade = np.asarray(colour, np.float32)
            canvas[m] = shade
        for other in visible.values():
            other &= ~m
        visible[name] = visible.get(name, np.zeros_like(m)) | m
    H, W = canvas.shape[:2]
    gain = 1.0 + drift * np.sin(2 * np.pi * t / 3.0)
    ramp = 1.0 + 0.5 * drift * np.linspace(-1, 1, W, dtype=np.float32)[None, :, None] * np.cos(2 * np.pi * t / 4.0)
    canvas *= gain * ramp
    if noise:
        canvas += rng.normal(0.0, noise, canvas.shape).astype(np.float32)
    return np.clip(canvas, 0, 255).astype(np.uint8), visible

"""Reading a photograph for the hand detector: one clear error or a warning for odd files.

Refused (``PerceptionError``/``ResourceLimitError``, naming the file): a missing file, a folder, an
empty (0-byte) file, a video (the error says so and names ``mirror observe``), a file OpenCV cannot decode, a header
claiming more than ``video.MAX_PIXELS`` pixels (checked before decoding; ``read_photo`` decodes such a
JPEG 2, 4 or 8 times smaller a side instead, with a warning, as a phone's 24-megapixel photo), an image under
``MIN_SIDE`` pixels a side. Accepted with a warning: grey-scale (made 3-channel; the default views
use no colour, but ``--all-views``' skin regions find none in it) and 16-bit or floating-point
images (scaled to 8 bits by their maximum). An alpha channel is dropped; EXIF orientation is
applied; a PNG's colour profile is ignored, as OpenCV always does (``video.imread``: libpng's
warning about a damaged one is not printed). A truncated JPEG (``image_header.jpeg_truncated``: it
ends before its end-of-image marker) is read with a warning, as far as it decodes (libjpeg's own
``Premature end of JPEG file`` line is not printed), or refused when nothing of it decodes.
"""
from __future__ import annotations

import contextlib
import warnings
from pathlib import Path
from typing import NamedTuple

import cv2
import numpy as np

from reasoner.errors import PerceptionError, ResourceLimitError

from ..image_header import image_size, jpeg_truncated
from ..video import MAX_PIXELS, PIXEL_LIMIT, check_image_file, imread, jpeg_reduction

__all__ = ["MIN_SIDE", "Photo", "check_image_path", "read_image", "read_photo", "to_bgr8"]

MIN_SIDE = 16


def check_image_path(path, *, reducible: bool = False) -> Path:
    """Everything that can be said of ``path`` without decoding it (raises on a bad one;
    ``reducible``: a JPEG over the pixel limit that ``read_photo`` decodes smaller passes)."""
    p = Path(path)
    if not p.exists():
        raise PerceptionError("no such file", source=str(path))
    if p.is_dir():
        raise PerceptionError("is a folder, not an image file", source=str(path))
    size = check_image_file(p, reducible=reducible)
    if p.stat().st_size == 0:             # as ``video.open_video`` says of an empty video
        raise PerceptionError("the image file is empty (0 bytes)", source=str(path))
    if size is not None and min(size) < MIN_SIDE:
        raise PerceptionError(f"image is {size[0]}×{size[1]}, too small to show a hand "
                              f"(at least {MIN_SIDE} pixels a side)", source=str(path))
    if size is None and not cv2.haveImageReader(str(p)):
        frames = _video_frames(p)
        if frames > 1:
            raise PerceptionError(f"a video ({frames} frames), not an image: `mirror observe lab|consequences VIDEO` "
                                  "reads videos", source=str(path))
        raise PerceptionError("not an image file OpenCV can read (PNG, JPEG, WebP, GIF, BMP, TIFF, PNM, JPEG 2000, AVIF)",
                              source=str(path))
    return p


def _video_frames(p: Path) -> int:
    """How many frames OpenCV's video reader finds in ``p`` (0: not a video it can open)."""
    cap = cv2.VideoCapture(str(p))
    try:
        return int(cap.get(cv2.CAP_PROP_FRAME_COUNT) or 0) if cap.isOpened() else 0
    finally:
        cap.release()


class Photo(NamedTuple):
    """A decoded photograph: ``image`` H×W×3 uint8 BGR and ``scale`` (sx, sy), the original's pixels
    per decoded pixel ((1, 1) unless a large JPEG was decoded smaller)."""
    image: np.ndarray
    scale: tuple[float, float] = (1.0, 1.0)


_REDUCED = {2: cv2.IMREAD_REDUCED_COLOR_2, 4: cv2.IMREAD_REDUCED_COLOR_4, 8: cv2.IMREAD_REDUCED_COLOR_8}


def read_photo(path) -> Photo:
    """``read_image``, except that a JPEG over ``MAX_PIXELS`` is decoded 2, 4 or 8 times smaller a
    side (the least that fits; libjpeg scales while decoding), with a warning; ``Photo.scale``
    maps the decoded image's pixels back to the original's."""
    p = check_image_path(path, reducible=True)
    size = image_size(p)
    k = jpeg_reduction(p, size)
    if k <= 1:
        return Photo(_read_checked(p, str(path)))
    img = _decode(p, _REDUCED[k], str(path))
    h, w = img.shape[:2]
    ow, oh = (size[1], size[0]) if (w > h) != (size[0] > size[1]) and w != h else size   # EXIF turned it
    warnings.warn(f"{path}: {size[0]}×{size[1]} is over the limit of {PIXEL_LIMIT}: decoded at 1/{k} a side "
                  f"({w}×{h}); boxes and keypoints are in the original's pixels", stacklevel=2)
    return Photo(to_bgr8(img, str(path)), (ow / w, oh / h))


def read_image(path) -> np.ndarray:
    """The image at ``path`` as H×W×3 uint8 BGR (see the module doc for what is refused)."""
    return _read_checked(check_image_path(path), str(path))


def _read_checked(p: Path, path: str) -> np.ndarray:
    """Decode ``p``, already checked by ``check_image_path``, at full size to H×W×3 uint8 BGR."""
    return to_bgr8(_decode(p, cv2.IMREAD_ANYDEPTH | cv2.IMREAD_ANYCOLOR, path), path)


def _decode(p: Path, flags: int, path: str) -> np.ndarray:
    truncated = jpeg_truncated(p)
    if truncated:
        from .landmarker import quiet  # the one silencer of C libraries' stderr lines
    try:
        with quiet() if truncated else contextlib.nullcontext():
            img = imread(p, flags)
    except cv2.error as exc:
        raise PerceptionError(f"cannot decode the image: {exc.msg.strip() if hasattr(exc, 'msg') else exc}",
                              source=str(path)) from None
    if img is None:
        raise PerceptionError(_TRUNCATED + ": nothing of it decodes" if truncated else
                              "not an image OpenCV can decode (unknown format, truncated or damaged)",
                              source=str(path))
    if truncated:
        warnings.warn(f"{path}: {_TRUNCATED}: read as far as it decodes (the rest of the picture is "
                      "the decoder's filling: hands there are not found)", stacklevel=3)
    return img


_TRUNCATED = "truncated JPEG (the file ends before its end-of-image marker)"


def to_bgr8(img: np.ndarray, source: str = "image") -> np.ndarray:
    """Convert a decoded image (grey, BGR, BGRA; 8/16-bit or float) to H×W×3 uint8 BGR."""
    if not isinstance(img, np.ndarray) or img.ndim not in (2, 3) or img.size == 0:
        raise PerceptionError(f"expected a 2-D grey or H×W×C image, got {getattr(img, 'shape', type(img))}",
                              source=source)
    h, w = img.shape[:2]
    if h * w > MAX_PIXELS:
        raise ResourceLimitError(f"image is {w}×{h}, more than the limit of {PIXEL_LIMIT}: downscale it",
                                 source=source)
    if min(h, w) < MIN_SIDE:
        raise PerceptionError(f"image is {w}×{h}, too small to show a hand (at least {MIN_SIDE} pixels a side)",
                              source=source)
    if img.dtype != np.uint8:
        top = float(np.nanmax(img)) if np.isfinite(img).any() else 0.0
        kind = f"{img.dtype.itemsize * 8}-bit" if np.issubdtype(img.dtype, np.integer) else "floating-point"
        warnings.warn(f"{source}: {kind} image, scaled to 8 bits by its maximum ({top:g})", stacklevel=2)
        scale = 255.0 / top if top > 0 else 0.0
        img = np.clip(np.nan_to_num(img.astype(np.float64)) * scale, 0, 255).astype(np.uint8)
    if img.ndim == 2 or img.shape[2] == 1:
        warnings.warn(f"{source}: grey-scale image, read as 3 equal channels: the default views use no "
                      "colour; --all-views' skin-colour regions find nothing in it", stacklevel=2)
        img = cv2.cvtColor(img.reshape(h, w), cv2.COLOR_GRAY2BGR)
    elif img.shape[2] == 4:
        img = cv2.cvtColor(img, cv2.COLOR_BGRA2BGR)
    elif img.shape[2] != 3:
        raise PerceptionError(f"image has {img.shape[2]} channels, expected 1, 3 or 4", source=source)
    return np.ascontiguousarray(img)

"""Video input shared by the perception plugins.

``open_video(source, depth=None)`` accepts a file OpenCV can read (avi, mp4, ...), a folder of
images (sorted by name), or an iterable of frames (H×W×3 uint8 BGR arrays), and optionally an
aligned depth stream (a folder of 16-bit PNGs, a ``.npy`` array T×H×W, or an iterable of arrays).
Iterating a ``Video`` yields ``Frame`` values; every problem is a ``PerceptionError`` naming the
source and the frame. A video file that ends before the frame count its header announces
(truncated, or damaged so that decoding stops) raises one at the end of the iteration, saying how
many frames were read. FFmpeg's own decoder messages (``[mjpeg @ 0x…] overread 8``) are silenced:
set ``OPENCV_FFMPEG_LOGLEVEL=16`` (errors) in the environment to see them.
"""
from __future__ import annotations

import itertools
import math
import os
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

# FFmpeg's raw log lines on stderr say nothing a user can act on; a short read is reported as a
# PerceptionError instead. Read when OpenCV first opens a file with FFmpeg; the user's setting wins.
os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")

import cv2
import numpy as np

from reasoner.errors import PerceptionError, ResourceLimitError
from reasoner.fileio import regular_file

from .image_header import image_size, png_profile_chunks

__all__ = [
    "IMAGE_SUFFIXES",
    "MAX_PIXELS",
    "PIXEL_LIMIT",
    "VIDEO_FOURCC",
    "Frame",
    "TruncatedVideoError",
    "Video",
    "check_image_file",
    "imread",
    "jpeg_reduction",
    "open_video",
    "read_ahead",
    "read_frames",
    "write_video",
]


class TruncatedVideoError(PerceptionError):
    """A video file that ended before the frame count its header announces; ``frames`` were read
    (a streaming pipeline can report what it found in them, with a warning)."""

    def __init__(self, message: str, *, frames: int, **kw):
        super().__init__(message, **kw)
        self.frames = frames

#: the video files ``write_video`` writes, by suffix, and their codec (any other path: a folder of PNGs)
VIDEO_FOURCC = {".avi": "MJPG", ".mp4": "mp4v", ".mkv": "MJPG"}
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".webp", ".bmp", ".tif", ".tiff", ".ppm", ".pgm")
DEFAULT_FPS = 30.0
#: Largest frame accepted (pixels; 4096×4096): bigger frames raise ``ResourceLimitError``.
MAX_PIXELS = 4096 * 4096
#: The limit as its messages say it: "16777216 pixels (4096×4096)".
PIXEL_LIMIT = f"{MAX_PIXELS} pixels" + (f" ({_side}×{_side})" if (_side := math.isqrt(MAX_PIXELS)) ** 2 == MAX_PIXELS else "")
#: Containers whose header counts the frames exactly; for others OpenCV estimates the count from
#: the duration, and a read one frame short of it is not taken for a truncated file.
_COUNTED = (".avi", ".mp4", ".m4v", ".mov")


@dataclass(frozen=True, eq=False)
class Frame:
    """One video frame: its 0-based ``index``, the BGR ``image`` (H×W×3 uint8), optional ``depth``
    (H×W, float32 metres or raw units) and its ``time`` in seconds."""
    index: int
    image: np.ndarray
    depth: np.ndarray | None = None
    time: float = 0.0

    @property
    def size(self) -> tuple[int, int]:
        """(width, height)."""
        return int(self.image.shape[1]), int(self.image.shape[0])


def jpeg_reduction(path, size: tuple[int, int] | None) -> int:
    """How many times smaller a side (1, 2, 4 or 8) the JPEG at ``path`` of header ``size`` must be
    decoded to stay within ``MAX_PIXELS`` (libjpeg scales while decoding: the full image is never in
    memory); 1 within the limit, 0 when it is no JPEG or even 1/8 a side is over it."""
    if size is None or size[0] * size[1] <= MAX_PIXELS:
        return 1
    with open(path, "rb") as f:
        if f.read(3) != b"\xff\xd8\xff":
            return 0
    return next((k for k in (2, 4, 8) if -(-size[0] // k) * -(-size[1] // k) <= MAX_PIXELS), 0)


def check_image_file(path, what: str = "image", *, reducible: bool = False) -> tuple[int, int] | None:
    """Refuse an image file whose header gives more than ``MAX_PIXELS`` pixels, before it is
    decoded (a small PNG can claim 30000×30000: gigabytes once decoded) — unless ``reducible`` and
    it is a JPEG that ``jpeg_reduction`` can decode within the limit. Anything but a regular
    file (a FIFO nobody writes to, a device) is refused before it is opened. Returns the header's
    ``(width, height)``, or ``None`` when ``image_header.image_size`` cannot read it."""
    regular_file(path)
    size = image_size(path)
    if size is not None and size[0] * size[1] > MAX_PIXELS and not (reducible and jpeg_reduction(path, size)):
        raise ResourceLimitError(f"{what} is {size[0]}×{size[1]} (from its header), more than the limit of "
                                 f"{PIXEL_LIMIT}: downscale it", source=str(path))
    return size


def imread(path, flags: int = cv2.IMREAD_COLOR) -> np.ndarray | None:
    """``cv2.imread(path, flags)``, except that a PNG's colour-profile chunks are left out before it
    is decoded (``image_header.png_profile_chunks``): OpenCV applies no colour profile, so the pixels
    are the same, and libpng's complaint about a damaged one (scikit-image's ``page.png``: ``libpng
    warning: iCCP: profile 'ICC Profile': 1000000h: invalid rendering intent``) is not printed on
    stderr. None when OpenCV cannot decode the file, as ``cv2.imread``."""
    spans = png_profile_chunks(path)
    if not spans:
        return cv2.imread(str(path), flags)
    data = Path(path).read_bytes()
    kept, last = bytearray(), 0
    for start, end in spans:
        kept += data[last:start]
        last = end
    kept += data[last:]
    return cv2.imdecode(np.frombuffer(bytes(kept), np.uint8), flags)


def _check_image(img, source: str, index: int) -> np.ndarray:
    if not isinstance(img, np.ndarray):
        raise PerceptionError(f"frame {index} is a {type(img).__name__}, expected a numpy array", source=source)
    if img.ndim >= 2 and img.shape[0] * img.shape[1] > MAX_PIXELS:
        raise ResourceLimitError(f"frame {index} is {img.shape[1]}×{img.shape[0]}, more than the limit of "
                                 f"{PIXEL_LIMIT}: downscale the video", source=source)
    if img.ndim == 2:
        img = cv2.cvtColor(img.astype(np.uint8), cv2.COLOR_GRAY2BGR)
    if img.ndim != 3 or img.shape[2] not in (3, 4):
        raise PerceptionError(f"frame {index} has shape {img.shape}, expected H×W×3", source=source)
    if img.shape[2] == 4:
        img = img[:, :, :3]
    if img.dtype != np.uint8:
        if np.issubdtype(img.dtype, np.floating) and img.size and float(np.nanmax(img)) <= 1.0:
            img = np.clip(img * 255.0, 0, 255)
        img = np.clip(img, 0, 255).astype(np.uint8)
    if img.shape[0] < 2 or img.shape[1] < 2:
        raise PerceptionError(f"frame {index} is {img.shape[1]}×{img.shape[0]}, too small", source=source)
    return np.ascontiguousarray(img)


class _DepthStream:
    """Aligned depth frames from a PNG folder, a .npy file or an iterable of arrays."""

    def __init__(self, depth, source: str):
        self.source = source
        self.length: int | None = None
        if isinstance(depth, (str, os.PathLike)):
            path = Path(depth)
            if path.is_dir():
                files = sorted(p for p in path.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
                if not files:
                    raise PerceptionError("depth folder holds no images", source=str(path))
                self.length = len(files)
                self._it = (self._read_png(p) for p in files)
            elif path.suffix.lower() == ".npy":
                try:
                    arr = np.load(path, mmap_mode="r")
                except (OSError, ValueError) as exc:
                    raise PerceptionError(f"cannot read depth array: {exc}", source=str(path)) from None
                if arr.ndim != 3:
                    raise PerceptionError(f"depth array has shape {arr.shape}, expected T×H×W", source=str(path))
                self.length = int(arr.shape[0])
                self._it = (np.asarray(a, dtype=np.float32) for a in arr)
            elif not path.exists():
                raise PerceptionError("no such depth file or folder", source=str(path))
            else:
                raise PerceptionError("depth must be a folder of 16-bit PNGs or a .npy array", source=str(path))
        elif isinstance(depth, np.ndarray):
            if depth.ndim != 3:
                raise PerceptionError(f"depth array has shape {depth.shape}, expected T×H×W", source=source)
            self.length = int(depth.shape[0])
            self._it = (np.asarray(a, dtype=np.float32) for a in depth)
        else:
            self._it = (np.asarray(a, dtype=np.float32) for a in depth)

    @staticmethod
    def _read_png(p: Path) -> np.ndarray:
        check_image_file(p, "depth image")
        img = imread(p, cv2.IMREAD_ANYDEPTH)
        if img is None:
            raise PerceptionError("unreadable depth image", source=str(p))
        return img.astype(np.float32)

    def next(self, index: int, shape: tuple[int, int]) -> np.ndarray:
        try:
            d = next(self._it)
        except StopIteration:
            raise PerceptionError(f"depth stream ends at frame {index}, before the video does",
                                  source=self.source) from None
        if d.shape[:2] != shape:
            raise PerceptionError(f"depth frame {index} is {d.shape[1]}×{d.shape[0]}, video frame is "
                                  f"{shape[1]}×{shape[0]}", source=self.source)
        return d

    def assert_exhausted(self, n: int) -> None:
        if self.length is not None and self.length != n:
            raise PerceptionError(f"depth stream has {self.length} frames, video has {n}", source=self.source)
        if self.length is None:
            try:
                next(self._it)
            except StopIteration:
                return
            raise PerceptionError(f"depth stream is longer than the video ({n} frames)", source=self.source)


@dataclass(eq=False)
class Video:
    """A readable frame source; iterate it (once per ``open_video``) for ``Frame`` values.

    ``fps`` comes from the container (or ``DEFAULT_FPS`` for folders and iterators), ``size`` is
    (width, height) of the first frame; every later frame must have that size. ``limit``: at most
    that many frames are read (``open_video(..., max_frames=N)``; ``frame_count`` is then at most N).
    """
    source: str
    fps: float
    size: tuple[int, int]
    frame_count: int | None
    _frames: Iterator[np.ndarray] = field(repr=False, default=None)
    _first: np.ndarray | None = field(repr=False, default=None)
    _depth: _DepthStream | None = field(repr=False, default=None)
    _used: bool = field(repr=False, default=False)
    _announced: int | None = field(repr=False, default=None)   # a video file's header frame count
    _slack: int = field(repr=False, default=0)                 # frames short of it still complete
    limit: int | None = None                                   # frames read at most (None: all)
    _files: tuple = field(repr=False, default=())              # an image folder's files, in order

    def __iter__(self) -> Iterator[Frame]:
        if self._used:
            raise PerceptionError("this video was already read; open it again", source=self.source)
        self._used = True
        w, h = self.size
        n = 0
        source = _chain(self._first, self._frames)
        try:
            for img in source if self.limit is None else itertools.islice(source, self.limit):
                where = str(self._files[n]) if n < len(self._files) else self.source   # a folder's frame: its file
                img = _check_image(img, where, n)
                if img.shape[:2] != (h, w):
                    raise PerceptionError(f"frame {n} is {img.shape[1]}×{img.shape[0]}, earlier frames are {w}×{h}"
                                          + (f" (as {self._files[0].name}, the folder's first image)" if self._files
                                             else ""), source=where)
                depth = self._depth.next(n, (h, w)) if self._depth is not None else None
                yield Frame(n, img, depth, n / self.fps)
                n += 1
        finally:
            source.close()      # the decoder (a capture) is released at once, also after the limit
        if self.limit is not None and n >= self.limit:
            return              # the frames asked for were read: the rest (and the depth's) is not looked at
        if self._announced is not None and n < self._announced - self._slack:
            raise TruncatedVideoError(f"the video file ended early: {n} of the {self._announced} frames its header "
                                      f"announces were read (a truncated or damaged file)", frames=n,
                                      source=self.source)
        if self._depth is not None:
            self._depth.assert_exhausted(n)

    @property
    def has_depth(self) -> bool:
        return self._depth is not None


def _chain(first, rest):
    if first is not None:
        yield first
    yield from rest


def _capture_frames(cap) -> Iterator[np.ndarray]:
    try:
        while True:
            ok, img = cap.read()
            if not ok:
                break
            yield img
    finally:
        cap.release()


def _folder_frames(files: list[Path]) -> Iterator[np.ndarray]:
    for i, p in enumerate(files):
        check_image_file(p, f"frame {i}")
        img = imread(p, cv2.IMREAD_COLOR)
        if img is None:
            raise PerceptionError("unreadable image in the sequence", source=str(p))
        yield img


_SCAN_CHUNK = 1 << 20


def _mp4_without_index(path: Path) -> bool:
    """Whether ``path`` is an ISO-BMFF file (MP4/MOV: an ``ftyp`` box first) whose bytes nowhere hold
    ``moov`` (its index). Read in 1 MiB chunks, never whole; False when it cannot be read."""
    try:
        with open(path, "rb") as handle:
            head = handle.read(8)
            if len(head) < 8 or head[4:8] != b"ftyp":
                return False
            tail = head[-3:]
            while chunk := handle.read(_SCAN_CHUNK):
                if b"moov" in tail + chunk:     # a 'moov' split across two chunks is still found
                    return False
                tail = chunk[-3:]
            return True
    except OSError:
        return False


def open_video(source, depth=None, fps: float | None = None, max_frames: int | None = None) -> Video:
    """Open ``source`` (path to a video file or image folder, or an iterable of frames).

    ``depth``: optional aligned depth stream (PNG folder, ``.npy`` T×H×W, array or iterable).
    ``fps`` overrides the frame rate. ``max_frames``: read at most the first that many frames (to
    try a long clip on its start; the frames are streamed as always, so memory does not grow with
    it); ``frame_count`` is then at most that, and the file's end is not checked. Raises
    ``PerceptionError`` for missing, unreadable or empty sources.
    """
    if max_frames is not None and (isinstance(max_frames, bool) or not isinstance(max_frames, int)
                                   or max_frames < 1):
        raise PerceptionError(f"max_frames must be a whole number >= 1, got {max_frames!r}")
    if isinstance(source, Video):
        return source if max_frames is None else _limited(source, max_frames)
    announced, slack, image_name, files = None, 0, False, ()
    if isinstance(source, (str, os.PathLike)):
        path = Path(source)
        name = str(path)
        if not path.exists():
            raise PerceptionError("no such video file or image folder", source=name)
        if path.is_dir():
            files = sorted(p for p in path.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
            if not files:
                raise PerceptionError(f"image folder holds no images ({', '.join(IMAGE_SUFFIXES)})", source=name)
            frames = _folder_frames(files)
            count = len(files)
            files = tuple(files)
            rate = fps or DEFAULT_FPS
        else:
            if path.is_file() and path.stat().st_size == 0:
                raise PerceptionError("the video file is empty (0 bytes)", source=name)
            check_image_file(path, "frame 0")   # a single image read as a video
            image_name = path.suffix.lower() in IMAGE_SUFFIXES
            cap = cv2.VideoCapture(name)
            if not cap.isOpened():
                cap.release()
                if _mp4_without_index(path):
                    raise PerceptionError("this MP4/MOV file has no index (no 'moov' box): it is truncated, "
                                          "cut before its index was written", source=name)
                raise PerceptionError("OpenCV cannot read this file as a video", source=name)
            width, height = int(cap.get(cv2.CAP_PROP_FRAME_WIDTH) or 0), int(cap.get(cv2.CAP_PROP_FRAME_HEIGHT) or 0)
            if width * height > MAX_PIXELS:     # the container's header: refuse before decoding a frame
                cap.release()
                raise ResourceLimitError(f"frames are {width}×{height}, more than the limit of {PIXEL_LIMIT}: "
                                         f"downscale the video", source=name)
            rate = fps or float(cap.get(cv2.CAP_PROP_FPS) or 0.0) or DEFAULT_FPS
            reported = int(cap.get(cv2.CAP_PROP_FRAME_COUNT) or 0)
            count = reported if reported > 0 else None
            announced, slack = count, 0 if path.suffix.lower() in _COUNTED else 1
            frames = _capture_frames(cap)
    else:
        name = f"<{type(source).__name__}>"
        if isinstance(source, np.ndarray):
            if source.ndim not in (3, 4):
                raise PerceptionError(f"frame array has shape {source.shape}, expected T×H×W(×3)", source=name)
            count = int(source.shape[0])
            frames = iter(list(source))
        else:
            try:
                frames = iter(source)
            except TypeError:
                raise PerceptionError(f"cannot read frames from a {type(source).__name__}") from None
            count = len(source) if hasattr(source, "__len__") else None
        rate = fps or DEFAULT_FPS
    try:
        first = next(frames)
    except StopIteration:
        if image_name:   # named as an image, and no frame of it decodes: say so, as `mirror hands` does
            raise PerceptionError("not an image file OpenCV can read (its name says image; nor is it a video "
                                  "OpenCV reads)", source=name) from None
        if announced:
            raise PerceptionError(f"the video file ended early: none of the {announced} frames its header "
                                  f"announces could be read (a truncated or damaged file)", source=name) from None
        raise PerceptionError("the video has no frames", source=name) from None
    first = _check_image(first, name, 0)
    if rate <= 0:
        raise PerceptionError(f"frame rate must be positive, got {rate}", source=name)
    dstream = _DepthStream(depth, name if not isinstance(depth, (str, os.PathLike)) else str(depth)) \
        if depth is not None else None
    exact = not (isinstance(source, (str, os.PathLike)) and Path(source).is_file())  # containers estimate
    if dstream is not None and exact and count is not None and dstream.length is not None and count != dstream.length:
        raise PerceptionError(f"depth stream has {dstream.length} frames, video has {count}", source=name)
    video = Video(name, float(rate), (int(first.shape[1]), int(first.shape[0])), count, frames, first, dstream,
                  _announced=announced, _slack=slack, _files=files)
    return video if max_frames is None else _limited(video, max_frames)


def _limited(video: Video, max_frames: int) -> Video:
    """``video`` read to at most ``max_frames`` frames (not yet read: it is the one returned)."""
    if video._used:
        raise PerceptionError("this video was already read; open it again", source=video.source)
    limit = max_frames if video.limit is None else min(video.limit, max_frames)
    video.limit = limit
    if video.frame_count is not None:
        video.frame_count = min(video.frame_count, limit)
    return video


def read_ahead(items: Iterable, size: int = 4) -> Iterator:
    """``items`` iterated by a reader thread at most ``size`` items ahead of the caller: decoding
    (and whatever the iterable does per item, e.g. a resize) runs on another core while the
    caller works, since OpenCV releases the GIL. The items and any error come in the same order
    as without it (a ``TruncatedVideoError`` after the frames read); closing the iterator stops
    the thread."""
    import queue
    import threading
    q: queue.Queue = queue.Queue(maxsize=max(1, int(size)))
    stop = threading.Event()
    end = object()

    def put(entry) -> bool:
        while not stop.is_set():
            try:
                q.put(entry, timeout=0.1)
                return True
            except queue.Full:
                continue
        return False

    def produce() -> None:
        it = iter(items)
        try:
            for item in it:
                if not put((item, None)):
                    return
            put((end, None))
        except BaseException as exc:     # noqa: BLE001 — handed to the caller, raised there
            put((end, exc))
        finally:
            close = getattr(it, "close", None)
            if close is not None and stop.is_set():
                close()

    thread = threading.Thread(target=produce, name="mirror-read-ahead", daemon=True)
    thread.start()
    try:
        while True:
            item, exc = q.get()
            if item is end:
                if exc is not None:
                    raise exc
                return
            yield item
    finally:
        stop.set()
        thread.join(timeout=5)


def read_frames(source, depth=None, fps: float | None = None) -> list[Frame]:
    """All frames of ``source`` as a list (small videos and tests)."""
    return list(open_video(source, depth, fps))


def write_video(path, frames: Iterable[np.ndarray], fps: float = DEFAULT_FPS) -> Path:
    """Write BGR frames to ``path``: a video file (.avi MJPG / .mp4 mp4v) or, for a path without a
    video suffix, a folder of PNGs. The file appears only when complete (temporary + rename)."""
    path = Path(path)
    frames = iter(frames)
    try:
        first = next(frames)
    except StopIteration:
        raise PerceptionError("no frames to write", source=str(path)) from None
    h, w = first.shape[:2]
    suffix = path.suffix.lower()
    if suffix in VIDEO_FOURCC:
        fourcc = VIDEO_FOURCC[suffix]
        tmp = path.with_name(f".{path.stem}.tmp{suffix}")
        writer = cv2.VideoWriter(str(tmp), cv2.VideoWriter_fourcc(*fourcc), float(fps), (w, h))
        if not writer.isOpened():
            raise PerceptionError("OpenCV cannot open a video writer here", source=str(path))
        try:
            for img in _chain(first, frames):
                if img.shape[:2] != (h, w):
                    raise PerceptionError("frames of changing size", source=str(path))
                writer.write(np.ascontiguousarray(img))
        finally:
            writer.release()
        os.replace(tmp, path)
        return path
    path.mkdir(parents=True, exist_ok=True)
    for i, img in enumerate(_chain(first, frames)):
        if not cv2.imwrite(str(path / f"{i:05d}.png"), img):
            raise PerceptionError(f"cannot write frame {i}", source=str(path))
    return path

"""Atomic file writing: a crash or a full disk mid-write leaves the previous file intact."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

from .errors import MirrorError


def atomic_write(path: str | os.PathLike, data: str | bytes, encoding: str = "utf-8") -> Path:
    """Write ``data`` to ``path`` via a temporary file in the same folder, fsync, then rename."""
    path = Path(path)
    payload = data.encode(encoding) if isinstance(data, str) else data
    folder = path.parent if str(path.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise MirrorError(f"cannot write {path}: {exc.strerror or exc}") from exc
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(payload)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise MirrorError(f"cannot write {path}: {exc.strerror or exc}; the previous file is intact") from exc
    return path


def read_text(path: str | os.PathLike) -> str:
    """Read a UTF-8 text file, turning I/O and decoding failures into a ``MirrorError``."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise MirrorError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise MirrorError(f"{path}: is a directory, expected a file") from None
    except OSError as exc:
        raise MirrorError(f"{path}: cannot read: {exc.strerror or exc}") from None
    if b"\x00" in raw:
        raise MirrorError(f"{path}: binary file (NUL bytes), expected UTF-8 text")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise MirrorError(f"not valid UTF-8 text (byte {exc.start})", source=str(path), line=line) from None

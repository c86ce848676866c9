"""An image file's width and height from its header, without decoding it.

``image_size(path)`` knows PNG, JPEG, BMP, TIFF and the PNM family (PBM/PGM/PPM/PAM), whatever
the file's suffix (the magic bytes decide). It reads at most a few KiB (JPEG: its segment headers,
seeking past their bodies), so a 2.6 MB PNG that claims 30000×30000 pixels is measured in
microseconds instead of being decoded into gigabytes. It returns ``None`` for another format or a
header it cannot read: the decoder then reports the file as unreadable as before.
"""
from __future__ import annotations

import os
import struct

__all__ = ["image_size"]

_PNG = b"\x89PNG\r\n\x1a\n"
#: JPEG start-of-frame markers (the baseline, progressive, lossless and arithmetic variants).
_SOF = {0xC0, 0xC1, 0xC2, 0xC3, 0xC5, 0xC6, 0xC7, 0xC9, 0xCA, 0xCB, 0xCD, 0xCE, 0xCF}
_MAX_SEGMENTS = 4096


def image_size(path: str | os.PathLike) -> tuple[int, int] | None:
    """``(width, height)`` read from the header of the image file at ``path``, or ``None``."""
    try:
        with open(path, "rb") as f:
            head = f.read(32)
            if head.startswith(_PNG):
                return _png(head)
            if head.startswith(b"\xff\xd8"):
                return _jpeg(f)
            if head.startswith(b"BM"):
                return _bmp(head)
            if head[:4] in (b"II*\x00", b"MM\x00*"):
                return _tiff(f, head)
            if len(head) > 2 and head[:1] == b"P" and head[1:2] in b"1234567" and head[2:3].isspace():
                f.seek(0)
                return _pnm(f.read(4096))
    except (OSError, struct.error, ValueError):
        return None
    return None


def _png(head: bytes) -> tuple[int, int] | None:
    if head[12:16] != b"IHDR":
        return None
    return struct.unpack(">II", head[16:24])


def _jpeg(f) -> tuple[int, int] | None:
    f.seek(2)
    for _ in range(_MAX_SEGMENTS):
        byte = f.read(1)
        while byte and byte != b"\xff":       # garbage between segments
            byte = f.read(1)
        while byte == b"\xff":                # fill bytes
            byte = f.read(1)
        if not byte:
            return None
        marker = byte[0]
        if marker == 0xD9 or marker == 0xDA:  # end of image, or scan data before any frame header
            return None
        if 0xD0 <= marker <= 0xD7 or marker == 0x01:
            continue                          # stand-alone markers
        (length,) = struct.unpack(">H", f.read(2))
        if length < 2:
            return None
        if marker in _SOF:
            _, height, width = struct.unpack(">BHH", f.read(5))
            return (width, height) if height else None   # height 0: given later (DNL), unknown here
        f.seek(length - 2, os.SEEK_CUR)
    return None


def _bmp(head: bytes) -> tuple[int, int] | None:
    (dib,) = struct.unpack("<I", head[14:18])
    if dib == 12:                             # BITMAPCOREHEADER
        width, height = struct.unpack("<HH", head[18:22])
    elif dib >= 40:
        width, height = struct.unpack("<ii", head[18:26])
    else:
        return None
    return abs(width), abs(height)            # a negative height is a top-down bitmap


def _tiff(f, head: bytes) -> tuple[int, int] | None:
    end = "<" if head[:2] == b"II" else ">"
    (offset,) = struct.unpack(end + "I", head[4:8])
    f.seek(offset)
    (count,) = struct.unpack(end + "H", f.read(2))
    found = {}
    for _ in range(min(count, _MAX_SEGMENTS)):
        tag, kind, _, value = struct.unpack(end + "HHI4s", f.read(12))
        if tag in (256, 257):                 # ImageWidth, ImageLength: SHORT or LONG
            found[tag] = struct.unpack(end + ("H" if kind == 3 else "I"), value[:2 if kind == 3 else 4])[0]
    return (found[256], found[257]) if 256 in found and 257 in found else None


def _pnm(data: bytes) -> tuple[int, int] | None:
    if data[1:2] == b"7":                     # PAM: "WIDTH n" / "HEIGHT n" lines
        fields = {}
        for line in data.split(b"\n")[1:]:
            parts = line.split()
            if parts and parts[0] == b"ENDHDR":
                break
            if len(parts) == 2:
                fields[parts[0]] = parts[1]
        return (int(fields[b"WIDTH"]), int(fields[b"HEIGHT"])) if b"WIDTH" in fields and b"HEIGHT" in fields else None
    tokens = []
    for line in data[2:].split(b"\n"):
        tokens += line.split(b"#", 1)[0].split()
        if len(tokens) >= 2:
            return int(tokens[0]), int(tokens[1])
    return None

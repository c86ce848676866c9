"""An image file's width and height from its header, without decoding it.

``image_size(path)`` knows every format this OpenCV build decodes: PNG, JPEG, BMP, TIFF (and
BigTIFF), the PNM family (PBM/PGM/PPM/PAM) and PFM, WebP (lossy ``VP8 ``, lossless ``VP8L`` and
extended ``VP8X``), GIF, Sun raster, Radiance HDR, JPEG 2000 (a raw codestream or a JP2 file) and
AVIF, whatever the file's suffix (the magic bytes decide). It reads at most a few KiB (JPEG, TIFF,
JP2, AVIF: their segment, directory or box headers, seeking past their bodies), so a 2.6 MB PNG
that claims 30000×30000 pixels, or a 40-byte GIF whose screen is 20000×20000 (3 GB and 4 s in
OpenCV's decoder), is measured in microseconds instead of being decoded into gigabytes. Where a
file states two sizes (a JP2 file's header box and its codestream; an AVIF's image and its alpha
or thumbnail) the largest is given. It returns ``None`` for another format or a header it cannot
read: the decoder then reports the file as unreadable as before.

``jpeg_truncated(path)`` tells a JPEG file that ends before its end-of-image marker (cut inside a
segment or inside its compressed data): libjpeg decodes such a file only in part, and says so on
stderr itself (``Premature end of JPEG file``).
"""
from __future__ import annotations

import os
import re
import struct
from itertools import islice

__all__ = ["image_size", "jpeg_truncated", "png_profile_chunks"]

_PNG = b"\x89PNG\r\n\x1a\n"
#: JPEG start-of-frame markers (the baseline, progressive, lossless and arithmetic variants).
_SOF = {0xC0, 0xC1, 0xC2, 0xC3, 0xC5, 0xC6, 0xC7, 0xC9, 0xCA, 0xCB, 0xCD, 0xCE, 0xCF}
_MAX_SEGMENTS = 4096
_JP2 = b"\x00\x00\x00\x0cjP  \r\n\x87\n"
_SUN_RASTER = b"\x59\xa6\x6a\x95"
#: The resolution line that ends a Radiance HDR header ("-Y 480 +X 640"; either axis first, either sign).
_HDR_SIZE = re.compile(rb"[-+]([XY]) +(\d+) +[-+]([XY]) +(\d+)[ \t\r]*\n")
#: A PNM header's tokens: a comment to the end of its line (skipped), or a word whitespace ends.
_PNM_TOKEN = re.compile(rb"#[^\n]*\n|(\S+)(?=\s)")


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
            if head[:4] in (b"II*\x00", b"MM\x00*", b"II+\x00", b"MM\x00+"):     # TIFF, BigTIFF
                return _tiff(f, head)
            if len(head) > 2 and head[:1] == b"P" and head[1:2] in b"1234567Ff" and head[2:3].isspace():
                f.seek(0)
                return _pnm(f.read(4096))     # PFM ("PF"/"Pf", then width and height) reads like a PNM
            if head[:4] == b"RIFF" and head[8:12] == b"WEBP":
                return _webp(head)
            if head[:6] in (b"GIF87a", b"GIF89a") and len(head) >= 13:      # all of the screen descriptor
                return struct.unpack("<HH", head[6:10])    # the logical screen: what the decoder allocates
            if head.startswith(_SUN_RASTER):
                return struct.unpack(">II", head[4:12])
            if head.startswith(b"#?"):
                f.seek(0)
                return _hdr(f.read(4096))
            if head.startswith(b"\xff\x4f\xff\x51"):
                return _j2k_siz(head)
            if head.startswith(_JP2):
                return _jp2(f)
            if head[4:8] == b"ftyp":
                return _avif(f, head)
    except (OSError, struct.error, ValueError, IndexError):
        return None
    return None


def png_profile_chunks(path: str | os.PathLike) -> list[tuple[int, int]]:
    """The ``(start, end)`` byte ranges of the colour-profile chunks (``iCCP``) of the PNG file at
    ``path``, read from the chunk headers before the image data (seeking past their bodies); ``[]``
    for a PNG without one, another format or a file that cannot be read. OpenCV applies no colour
    profile, so a decoder given the file without them yields the same pixels, and libpng's check of a
    damaged profile (``libpng warning: iCCP: ...`` on stderr) has nothing left to say."""
    spans = []
    try:
        with open(path, "rb") as f:
            if f.read(8) != _PNG:
                return []
            pos = 8
            for _ in range(_MAX_SEGMENTS):
                header = f.read(8)
                if len(header) < 8:
                    break
                length, kind = struct.unpack(">I4s", header)
                if kind in (b"IDAT", b"IEND"):
                    break
                if kind == b"iCCP":
                    spans.append((pos, pos + 12 + length))
                pos += 12 + length
                f.seek(pos)
    except (OSError, struct.error):
        return []
    return spans


def jpeg_truncated(path: str | os.PathLike) -> bool:
    """Does the JPEG file at ``path`` end before its end-of-image marker (``FF D9``)? Its segment
    headers are walked to the first scan (seeking past their bodies: an EXIF thumbnail's own
    marker is not taken for the image's), then the compressed data is searched from the end back
    (a whole file is read only when it is truncated). A segment running past the end of the file
    is truncation too. False for another format, an image with its marker (trailing bytes after it
    allowed) or a file that cannot be read."""
    try:
        with open(path, "rb") as f:
            if f.read(2) != b"\xff\xd8":
                return False
            scan = _jpeg_scan_start(f)
            if scan is None:
                return True
            if scan < 0:        # an end-of-image marker before any scan: not cut short
                return False
            end = f.seek(0, os.SEEK_END)
            while end > scan:
                start = max(scan, end - 65536)
                f.seek(start)
                if b"\xff\xd9" in f.read(end - start + 1):   # (+1: a marker across two chunks)
                    return False
                end = start
            return True
    except OSError:
        return False


def _jpeg_scan_start(f) -> int | None:
    """The offset of a JPEG's first compressed data (after its start-of-scan header), ``-1`` when
    the end-of-image marker comes first, ``None`` when the file ends (or a length runs past its
    end) before either."""
    size = os.fstat(f.fileno()).st_size
    f.seek(2)
    for _ in range(_MAX_SEGMENTS):
        byte = f.read(1)
        while byte and byte != b"\xff":
            byte = f.read(1)
        while byte == b"\xff":
            byte = f.read(1)
        if not byte:
            return None
        marker = byte[0]
        if marker == 0xD9:
            return -1
        if 0xD0 <= marker <= 0xD7 or marker == 0x01:
            continue
        head = f.read(2)
        if len(head) < 2:
            return None
        (length,) = struct.unpack(">H", head)
        if f.tell() + length - 2 > size:
            return None
        f.seek(length - 2, os.SEEK_CUR)
        if marker == 0xDA:
            return f.tell()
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
    """The first image file directory's ImageWidth and ImageLength (classic TIFF, or BigTIFF: 64-bit
    offsets and counts, 20-byte entries)."""
    end = "<" if head[:2] == b"II" else ">"
    big = head[2:4] in (b"+\x00", b"\x00+")
    if big:
        (offset,) = struct.unpack(end + "Q", head[8:16])
    else:
        (offset,) = struct.unpack(end + "I", head[4:8])
    f.seek(offset)
    (count,) = struct.unpack(end + ("Q" if big else "H"), f.read(8 if big else 2))
    entry = end + ("HHQ8s" if big else "HHI4s")
    size = struct.calcsize(entry)
    found = {}
    for _ in range(min(count, _MAX_SEGMENTS)):
        tag, kind, _, value = struct.unpack(entry, f.read(size))
        if tag in (256, 257):                 # ImageWidth, ImageLength: SHORT, LONG or (BigTIFF) LONG8
            code = {3: "H", 4: "I", 16: "Q"}.get(kind)
            if code is None:
                return None
            found[tag] = struct.unpack(end + code, value[:struct.calcsize(code)])[0]
    return (found[256], found[257]) if 256 in found and 257 in found else None


def _pnm(data: bytes) -> tuple[int, int] | None:
    """PNM/PFM: the first two numbers after the magic; PAM: its WIDTH and HEIGHT lines, read only
    once its ENDHDR line is there. A number counts only when whitespace follows it, so a file cut
    inside its header ("53" cut to "5") gives None, not a wrong size."""
    if data[1:2] == b"7":                     # PAM: "WIDTH n" / "HEIGHT n" lines
        fields = {}
        for line in data.split(b"\n")[1:-1]:  # the last piece is not a whole line
            parts = line.split()
            if parts and parts[0] == b"ENDHDR":
                return (int(fields[b"WIDTH"]), int(fields[b"HEIGHT"])) if b"WIDTH" in fields and b"HEIGHT" in fields \
                    else None
            if len(parts) == 2:
                fields[parts[0]] = parts[1]
        return None
    tokens = list(islice((m.group(1) for m in _PNM_TOKEN.finditer(data, 2) if m.group(1) is not None), 2))
    return (int(tokens[0]), int(tokens[1])) if len(tokens) == 2 else None


def _webp(head: bytes) -> tuple[int, int] | None:
    kind = head[12:16]
    if len(head) < 30:                        # every kind's sizes end by byte 30
        return None
    if kind == b"VP8 ":                       # a key frame's start code, then 14-bit width and height
        if head[23:26] != b"\x9d\x01\x2a":
            return None
        width, height = struct.unpack("<HH", head[26:30])
        return width & 0x3FFF, height & 0x3FFF
    if kind == b"VP8L":                       # signature 0x2f, then width-1 and height-1 in 14 bits each
        if head[20] != 0x2F:
            return None
        (bits,) = struct.unpack("<I", head[21:25])
        return (bits & 0x3FFF) + 1, ((bits >> 14) & 0x3FFF) + 1
    if kind == b"VP8X":                       # flags, 3 reserved bytes, canvas width-1 and height-1 in 24 bits
        return (int.from_bytes(head[24:27], "little") + 1, int.from_bytes(head[27:30], "little") + 1)
    return None


def _hdr(data: bytes) -> tuple[int, int] | None:
    end = data.find(b"\n\n")                # the header ends with an empty line, the resolution line follows
    if end < 0:
        return None
    m = _HDR_SIZE.match(data, end + 2)
    if m is None or m.group(1) == m.group(3):
        return None
    sizes = {m.group(1): int(m.group(2)), m.group(3): int(m.group(4))}
    return sizes[b"X"], sizes[b"Y"]


def _j2k_siz(data: bytes) -> tuple[int, int] | None:
    """A JPEG 2000 codestream's SIZ segment (it must follow the SOC marker): the image area is
    Xsiz − XOsiz by Ysiz − YOsiz."""
    if len(data) < 24 or data[:4] != b"\xff\x4f\xff\x51":
        return None
    xsiz, ysiz, xo, yo = struct.unpack(">IIII", data[8:24])
    return (xsiz - xo, ysiz - yo) if xsiz > xo and ysiz > yo else None


def _boxes(f, start: int, end: int | None):
    """(type, body offset, body end) of each ISO base media box from ``start`` to ``end`` (the end
    of the file when None), seeking past their bodies; at most ``_MAX_SEGMENTS`` boxes."""
    pos = start
    for _ in range(_MAX_SEGMENTS):
        if end is not None and pos + 8 > end:
            return
        f.seek(pos)
        header = f.read(8)
        if len(header) < 8:
            return
        size, kind = struct.unpack(">I4s", header)
        body = pos + 8
        if size == 1:                         # a 64-bit size follows the type
            (size,) = struct.unpack(">Q", f.read(8))
            body += 8
        elif size == 0:                       # the box runs to the end of its parent (or of the file)
            size = (end if end is not None else f.seek(0, os.SEEK_END)) - pos
        if size < body - pos:
            return
        yield kind, body, pos + size
        pos += size


def _largest(sizes) -> tuple[int, int] | None:
    sizes = [s for s in sizes if s is not None]
    return max(sizes, key=lambda s: s[0] * s[1]) if sizes else None


def _jp2(f) -> tuple[int, int] | None:
    """A JP2 file: the header box's ``ihdr`` (height, then width) and the codestream's SIZ."""
    sizes = []
    for kind, body, end in _boxes(f, 0, None):
        if kind == b"jp2h":
            for sub, sub_body, _ in _boxes(f, body, end):
                if sub == b"ihdr":
                    f.seek(sub_body)
                    height, width = struct.unpack(">II", f.read(8))
                    sizes.append((width, height))
        elif kind == b"jp2c":
            f.seek(body)
            sizes.append(_j2k_siz(f.read(24)))
            break                             # the codestream is the last box that matters
    return _largest(sizes)


def _avif(f, head: bytes) -> tuple[int, int] | None:
    """An AVIF (HEIF) file: every ``ispe`` (image spatial extent) property in ``meta/iprp/ipco``."""
    (ftyp_size,) = struct.unpack(">I", head[:4])
    f.seek(8)
    brands = f.read(max(0, min(ftyp_size, 1024) - 8))
    if not any(brands[i:i + 4] in (b"avif", b"avis") for i in range(0, len(brands) - 3, 4)):
        return None
    sizes = []
    for kind, body, end in _boxes(f, 0, None):
        if kind != b"meta":
            continue
        for sub, sub_body, sub_end in _boxes(f, body + 4, end):          # meta is a full box: skip version, flags
            if sub != b"iprp":
                continue
            for prop, prop_body, prop_end in _boxes(f, sub_body, sub_end):
                if prop != b"ipco":
                    continue
                for item, item_body, _ in _boxes(f, prop_body, prop_end):
                    if item == b"ispe":
                        f.seek(item_body + 4)                             # a full box too
                        sizes.append(struct.unpack(">II", f.read(8)))
        break
    return _largest(sizes)

"""Issue 21 §2: an image's size is read from its header and an oversized image refused before it
is decoded (a 2.6 MB PNG of 30000×30000 cost 5.6 GB and 42 s before the frame-size check)."""
from __future__ import annotations

import os
import struct
import zlib

import pytest

np = pytest.importorskip("numpy")
cv2 = pytest.importorskip("cv2")

from perception_plugins.image_header import image_size
from perception_plugins.video import MAX_PIXELS, check_image_file, open_video
from reasoner.errors import PerceptionError, ResourceLimitError


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def huge_png(path, width=30000, height=30000):
    """A PNG whose header claims ``width``×``height`` (its pixel data cut short: never decoded)."""
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
                     + _chunk(b"IDAT", zlib.compress(b"\0" * 1000)) + _chunk(b"IEND", b""))
    return path


def huge_jpeg(path, width=30000, height=30000):
    """A JPEG header (APP0, then a baseline frame header) claiming ``width``×``height``."""
    app0 = b"\xff\xe0" + struct.pack(">H", 16) + b"JFIF\0\x01\x01\0\0\x01\0\x01\0\0"
    sof = b"\xff\xc0" + struct.pack(">HBHHB", 11, 8, height, width, 1) + b"\x01\x11\x00"
    path.write_bytes(b"\xff\xd8" + app0 + b"\xff\xff" + sof + b"\xff\xd9")
    return path


@pytest.mark.parametrize("suffix", [".png", ".jpg", ".bmp", ".tif", ".ppm", ".pgm"])
def test_size_matches_the_decoder(tmp_path, suffix):
    img = np.random.default_rng(0).integers(0, 255, (37, 53, 3), np.uint8)
    if suffix == ".pgm":
        img = img[:, :, 0]
    path = tmp_path / f"a{suffix}"
    assert cv2.imwrite(str(path), img)
    decoded = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    assert image_size(path) == (decoded.shape[1], decoded.shape[0]) == (53, 37)


def test_sixteen_bit_png_and_pam(tmp_path):
    path = tmp_path / "depth.png"
    cv2.imwrite(str(path), np.zeros((20, 30), np.uint16))
    assert image_size(path) == (30, 20)
    pam = tmp_path / "a.pam"
    pam.write_bytes(b"P7\nWIDTH 7\nHEIGHT 5\nDEPTH 1\nMAXVAL 255\nTUPLTYPE GRAYSCALE\nENDHDR\n" + b"\0" * 35)
    assert image_size(pam) == (7, 5)
    pgm = tmp_path / "c.pgm"
    pgm.write_bytes(b"P2\n# a comment 999 999\n4 3\n255\n" + b"0 " * 12)
    assert image_size(pgm) == (4, 3)


@pytest.mark.parametrize("data", [b"", b"\x89PNG\r\n\x1a\n", b"\xff\xd8\xff", b"BM\0\0", b"II*\0\xff\xff\xff\x7f",
                                  b"P6\n", b"GIF89a....", b"not an image at all"])
def test_unknown_or_damaged_headers_give_none(tmp_path, data):
    path = tmp_path / "x.png"
    path.write_bytes(data)
    assert image_size(path) is None
    check_image_file(path)              # no verdict: the decoder reports it as before


def test_missing_file_gives_none(tmp_path):
    assert image_size(tmp_path / "missing.png") is None


@pytest.mark.parametrize("make", [huge_png, huge_jpeg])
def test_huge_image_refused_before_decoding(tmp_path, make):
    path = make(tmp_path / ("big.png" if make is huge_png else "big.jpg"))
    assert image_size(path) == (30000, 30000)
    with pytest.raises(ResourceLimitError, match=f"30000×30000 \\(from its header\\), more than the limit of {MAX_PIXELS}"):
        open_video(path)                # a single image as the video
    folder = tmp_path / "frames"
    folder.mkdir()
    cv2.imwrite(str(folder / "00000.png"), np.zeros((8, 8, 3), np.uint8))
    path.rename(folder / ("00001" + path.suffix))
    video = open_video(folder)          # frame 0 is fine; frame 1 is refused from its header
    with pytest.raises(ResourceLimitError, match="frame 1 is 30000×30000"):
        list(video)


def test_limit_edge_is_inclusive(tmp_path):
    ok = huge_png(tmp_path / "ok.png", 4096, 4096)
    check_image_file(ok)
    with pytest.raises(ResourceLimitError):
        check_image_file(huge_png(tmp_path / "over.png", 4097, 4096))


def test_huge_depth_image_refused(tmp_path):
    frames = tmp_path / "rgb"
    depth = tmp_path / "depth"
    frames.mkdir()
    depth.mkdir()
    cv2.imwrite(str(frames / "0.png"), np.zeros((8, 8, 3), np.uint8))
    huge_png(depth / "0.png")
    with pytest.raises(ResourceLimitError, match="depth image is 30000×30000"):
        list(open_video(frames, depth=depth))


def test_huge_training_image_refused(tmp_path):
    from perception_plugins.grasp.folders import load_image_folder
    (tmp_path / "pinch").mkdir()
    huge_png(tmp_path / "pinch" / "a.png")
    with pytest.raises(ResourceLimitError, match="30000×30000"):
        load_image_folder(tmp_path, 32, grey=True)


def test_damaged_image_still_unreadable(tmp_path):
    folder = tmp_path / "frames"
    folder.mkdir()
    (folder / "0.png").write_bytes(b"\x89PNG\r\n\x1a\n garbage")
    with pytest.raises(PerceptionError, match="unreadable image"):
        open_video(folder)


def test_huge_video_refused_from_its_container_header(tmp_path):
    from perception_plugins.video import write_video
    frame = np.zeros((4112, 4096, 3), np.uint8)   # MJPG keeps multiples of 16
    path = write_video(tmp_path / "big.avi", [frame, frame])
    with pytest.raises(ResourceLimitError, match="frames are 4096×4112, more than the limit"):
        open_video(path)


# ---------------------------------------------------------------- issue 23: every format OpenCV decodes

def _riff_webp(chunk: bytes) -> bytes:
    return b"RIFF" + struct.pack("<I", 4 + len(chunk)) + b"WEBP" + chunk


def _webp_chunk(fourcc: bytes, data: bytes) -> bytes:
    return fourcc + struct.pack("<I", len(data)) + data + (b"\0" if len(data) % 2 else b"")


def crafted_vp8(width, height):
    """A lossy WebP key frame header (frame tag, start code, 14-bit sizes) and no real data."""
    tag = (1 << 4) | (100 << 5)              # key frame, shown, first partition of 100 bytes
    return _riff_webp(_webp_chunk(b"VP8 ", struct.pack("<I", tag)[:3] + b"\x9d\x01\x2a"
                                  + struct.pack("<HH", width, height) + b"\0" * 64))


def crafted_vp8l(width, height):
    return _riff_webp(_webp_chunk(b"VP8L", b"\x2f" + struct.pack("<I", (width - 1) | ((height - 1) << 14)) + b"\0" * 64))


def crafted_vp8x(width, height):
    """An extended WebP whose canvas is ``width``×``height`` (24 bits each: up to 16777216)."""
    canvas = struct.pack("<I", 0) + struct.pack("<I", width - 1)[:3] + struct.pack("<I", height - 1)[:3]
    return _riff_webp(_webp_chunk(b"VP8X", canvas) + crafted_vp8(64, 64)[12:])


def crafted_gif(width, height):
    """A 40-byte GIF whose logical screen is ``width``×``height``: OpenCV's decoder allocates the
    screen first (20000×20000: 3 GB and 4 s here, then fails on the data)."""
    return (b"GIF89a" + struct.pack("<HHBBB", width, height, 0, 0, 0) + b"\x2c" + struct.pack("<HHHHB", 0, 0, 1, 1, 0)
            + b"\x08\x02\x4c\x01\x00\x3b")


def _siz(width, height):
    body = struct.pack(">HIIIIIIIIH", 0, width, height, 0, 0, width, height, 0, 0, 3) + b"\x07\x01\x01" * 3
    return b"\xff\x4f\xff\x51" + struct.pack(">H", len(body) + 2) + body


def _box(kind: bytes, body: bytes) -> bytes:
    return struct.pack(">I", len(body) + 8) + kind + body


def crafted_jp2(width, height, codestream=None):
    ihdr = _box(b"ihdr", struct.pack(">IIHBBBB", height, width, 3, 7, 7, 0, 0))
    return (_box(b"jP  ", b"\r\n\x87\n") + _box(b"ftyp", b"jp2 \0\0\0\0jp2 ") + _box(b"jp2h", ihdr)
            + _box(b"jp2c", codestream if codestream is not None else _siz(width, height)))


def crafted_avif(width, height):
    ispe = _box(b"ispe", b"\0\0\0\0" + struct.pack(">II", width, height))
    meta = _box(b"meta", b"\0\0\0\0" + _box(b"hdlr", b"\0" * 24) + _box(b"iprp", _box(b"ipco", ispe)))
    return _box(b"ftyp", b"avif\0\0\0\0avifmif1miaf") + meta + _box(b"mdat", b"\0" * 16)


JP2_SIGNATURE = b"\x00\x00\x00\x0cjP  \r\n\x87\n"

def crafted_bigtiff(width, height):
    """A little-endian BigTIFF: 64-bit offset to one directory of two LONG8 entries."""
    entries = b"".join(struct.pack("<HHQQ", tag, 16, 1, value) for tag, value in ((256, width), (257, height)))
    return b"II+\x00" + struct.pack("<HHQ", 8, 0, 16) + struct.pack("<Q", 2) + entries + struct.pack("<Q", 0)


CRAFTED = {
    "bigtiff": (crafted_bigtiff, 20000, 20000),
    "webp-vp8": (crafted_vp8, 16383, 16383),          # 14 bits: the largest a lossy WebP can say
    "webp-vp8l": (crafted_vp8l, 16384, 16384),
    "webp-vp8x": (crafted_vp8x, 20000, 20000),
    "gif": (crafted_gif, 20000, 20000),
    "sun-raster": (lambda w, h: struct.pack(">8I", 0x59A66A95, w, h, 24, w * h * 3, 1, 0, 0), 20000, 20000),
    "pfm": (lambda w, h: f"PF\n{w} {h}\n-1.0\n".encode(), 20000, 20000),
    "hdr": (lambda w, h: f"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y {h} +X {w}\n".encode(), 20000, 30000),
    "j2k": (_siz, 20000, 20000),
    "jp2": (crafted_jp2, 20000, 20000),
    "avif": (crafted_avif, 20000, 20000),
}


@pytest.mark.parametrize("kind", sorted(CRAFTED))
def test_crafted_huge_headers_are_measured_and_refused(tmp_path, kind):
    make, width, height = CRAFTED[kind]
    path = tmp_path / "big.img"                       # no telling suffix: the magic bytes decide
    path.write_bytes(make(width, height))
    assert image_size(path) == (width, height)
    with pytest.raises(ResourceLimitError, match=f"{width}×{height} \\(from its header\\)"):
        check_image_file(path)
    with pytest.raises(ResourceLimitError, match=f"frame 0 is {width}×{height}"):
        open_video(path)                              # a single image as the video: refused before OpenCV opens it


@pytest.mark.parametrize("kind", sorted(CRAFTED))
def test_crafted_headers_at_the_limit_pass(tmp_path, kind):
    make = CRAFTED[kind][0]
    path = tmp_path / "ok.img"
    path.write_bytes(make(4096, 4096))
    assert check_image_file(path) == (4096, 4096)


def test_a_jp2_file_is_measured_by_the_larger_of_its_header_box_and_codestream(tmp_path):
    path = tmp_path / "two.jp2"
    path.write_bytes(crafted_jp2(64, 64, codestream=_siz(20000, 20000)))   # a small header box, a huge codestream
    assert image_size(path) == (20000, 20000)
    path.write_bytes(crafted_jp2(64, 64, codestream=_siz(30, 20)[:10]))    # a codestream cut short: the box stands
    assert image_size(path) == (64, 64)


@pytest.mark.parametrize("data", [b"RIFF\0\0\0\0WEBP", b"RIFF\0\0\0\0WEBPVP8 \0\0\0\0\0\0\0\0\0\0\0\0\0\0",
                                  b"RIFF\0\0\0\0WEBPVP8L\0\0\0\0\x00", b"RIFF\0\0\0\0WEBPABCD", b"GIF89a\x01",
                                  b"#?RADIANCE\n\n", b"#?RADIANCE\n\n-Y 5 -Y 6\n", b"\xff\x4f\xff\x51\0\x29",
                                  JP2_SIGNATURE, JP2_SIGNATURE + b"\0\0\0\x01jp2c",
                                  b"\0\0\0\x14ftypavif\0\0\0\0avif", b"\0\0\0\x14ftypisom\0\0\0\0isom" + b"\0" * 40])
def test_short_or_damaged_new_headers_give_none(tmp_path, data):
    path = tmp_path / "x.webp"
    path.write_bytes(data)
    assert image_size(path) is None


def _pil_save(path, img, **kw):
    Image = pytest.importorskip("PIL.Image")
    Image.fromarray(np.ascontiguousarray(img[:, :, ::-1])).save(path, **kw)


def _write(path, img, writer):
    """Write ``img`` (BGR) to ``path`` with OpenCV (params) or Pillow (a dict of save options)."""
    if isinstance(writer, dict):
        _pil_save(path, img, **writer)
        return
    try:
        ok = cv2.imwrite(str(path), img.astype(np.float32) / 255 if path.suffix in (".pfm", ".hdr") else img, writer)
    except cv2.error:
        ok = False
    if not ok:
        pytest.skip(f"this OpenCV build cannot write {path.suffix}")


REAL = {   # name: (suffix, writer), each a file made by a real encoder
    "webp-lossy (VP8)": (".webp", [cv2.IMWRITE_WEBP_QUALITY, 80]),
    "webp-lossless (VP8L)": (".webp", [cv2.IMWRITE_WEBP_QUALITY, 101]),
    "webp-alpha (VP8X)": (".webp", "alpha"),
    "webp-exif (VP8X, Pillow)": (".webp", {"exif": b"Exif\0\0MM\0*\0\0\0\x08\0\0"}),
    "webp-animated (VP8X, Pillow)": (".webp", "animated"),
    "gif (Pillow)": (".gif", {}),
    "gif-animated (Pillow)": (".gif", "animated"),
    "sun-raster": (".ras", []),
    "pfm": (".pfm", []),
    "hdr": (".hdr", []),
    "jp2": (".jp2", []),
    "avif": (".avif", []),
    "bigtiff (Pillow)": (".tif", {"big_tiff": True}),
}


@pytest.mark.parametrize("name", sorted(REAL))
def test_size_of_real_files_matches_the_decoder(tmp_path, name):
    suffix, writer = REAL[name]
    img = np.random.default_rng(0).integers(0, 255, (37, 53, 3), np.uint8)
    path = tmp_path / f"a{suffix}"
    if writer == "alpha":
        _write(path, np.dstack([img, img[:, :, 0]]), [cv2.IMWRITE_WEBP_QUALITY, 80])
    elif writer == "animated":
        Image = pytest.importorskip("PIL.Image")
        frames = [Image.fromarray(img), Image.fromarray(255 - img)]
        frames[0].save(path, save_all=True, append_images=frames[1:])
    else:
        _write(path, img, writer)
    decoded = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    assert decoded is not None
    assert image_size(path) == (decoded.shape[1], decoded.shape[0]) == (53, 37)
    if name.startswith("bigtiff") and path.read_bytes()[:4] != b"II+\x00":
        pytest.skip("this Pillow writes no BigTIFF")
    if suffix == ".webp":
        chunk = path.read_bytes()[12:16]
        assert chunk == {"VP8": b"VP8 ", "VP8L": b"VP8L", "VP8X": b"VP8X"}[name.split("(")[1].split(",")[0].rstrip(")")]


def test_a_real_webp_over_the_limit_is_refused_before_decoding(tmp_path, monkeypatch):
    """A lossless WebP of one colour is a few KB however large (8192×8192: 2.6 KB, 426 MB decoded)."""
    path = tmp_path / "flat.webp"
    assert cv2.imwrite(str(path), np.full((4096, 4097, 3), 90, np.uint8), [cv2.IMWRITE_WEBP_QUALITY, 101])
    assert path.stat().st_size < 100_000 and path.read_bytes()[12:16] == b"VP8L"
    from perception_plugins.realhands import images
    monkeypatch.setattr(images, "imread", lambda *a: pytest.fail("decoded an image refused from its header"))
    with pytest.raises(ResourceLimitError, match="4097×4096 \\(from its header\\)"):
        images.read_image(path)


CLASSIC = {suffix[1:]: (suffix, []) for suffix in (".png", ".jpg", ".bmp", ".tif", ".ppm", ".pgm")}


@pytest.mark.parametrize("name", sorted(REAL) + sorted(CLASSIC))
def test_a_real_file_cut_anywhere_gives_its_size_or_none(tmp_path, name):
    """Every prefix of a real file (a download cut short) is measured right or not at all: never an
    exception, never a wrong size (a PFM or HDR header cut inside a number gave 5×37 for 53×37, a
    VP8X one cut at 16 bytes 1×1)."""
    suffix, writer = {**REAL, **CLASSIC}[name]
    img = np.random.default_rng(0).integers(0, 255, (37, 53, 3), np.uint8)
    whole = tmp_path / f"whole{suffix}"
    if writer in ("alpha", "animated"):
        writer = [cv2.IMWRITE_WEBP_QUALITY, 80] if suffix == ".webp" else {}
    _write(whole, img[:, :, 0] if suffix == ".pgm" else img, writer)
    size = whole.stat().st_size
    for n in sorted({*range(min(size, 400)), *range(400, size, 97)}, reverse=True):
        os.truncate(whole, n)                          # shorter and shorter
        assert image_size(whole) in (None, (53, 37)), n

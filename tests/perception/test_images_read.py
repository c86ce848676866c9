"""Issue 23, what bad input gets: reading photographs (``realhands.images``, ``video.imread``).

A PNG's colour profile is dropped before decoding (OpenCV applies none, so the pixels are the same):
libpng's ``iCCP`` complaint about a damaged profile (scikit-image's ``page.png``) no longer reaches a
user's terminal. WebP and GIF files claiming a huge size are refused from their header by ``mirror
hands`` like PNG and JPEG ones."""
from __future__ import annotations

import struct
import zlib
from pathlib import Path

import pytest

np = pytest.importorskip("numpy")
cv2 = pytest.importorskip("cv2")

from perception_plugins.image_header import png_profile_chunks
from perception_plugins.realhands.images import read_image
from perception_plugins.video import imread, open_video
from reasoner.cli import main
from reasoner.errors import PerceptionError, ResourceLimitError

ANY = cv2.IMREAD_ANYDEPTH | cv2.IMREAD_ANYCOLOR


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def _bad_profile() -> bytes:
    """Pillow's sRGB profile with its rendering intent set to 0x1000000 (page.png's fault): libpng
    warns 'iCCP: profile 'ICC Profile': 1000000h: invalid rendering intent' and ignores it."""
    ImageCms = pytest.importorskip("PIL.ImageCms")
    profile = bytearray(ImageCms.ImageCmsProfile(ImageCms.createProfile("sRGB")).tobytes())
    struct.pack_into(">I", profile, 64, 0x1000000)
    return bytes(profile)


def png_with_profile(path: Path, img: np.ndarray, profile: bytes | None = None) -> Path:
    """``img`` written by OpenCV as PNG, an ``iCCP`` chunk put in after ``IHDR``."""
    ok, data = cv2.imencode(".png", img)
    assert ok
    data = data.tobytes()
    iccp = _chunk(b"iCCP", b"ICC Profile\0\0" + zlib.compress(profile or _bad_profile()))
    path.write_bytes(data[:33] + iccp + data[33:])       # signature (8) + IHDR (25)
    return path


def _image(shape=(30, 50, 3), dtype=np.uint8, seed=1):
    top = 65535 if dtype == np.uint16 else 255
    return np.random.default_rng(seed).integers(0, top, shape).astype(dtype)


def test_profile_chunks_are_found_only_in_pngs_that_have_them(tmp_path):
    img = _image()
    plain = tmp_path / "plain.png"
    cv2.imwrite(str(plain), img)
    assert png_profile_chunks(plain) == []
    withp = png_with_profile(tmp_path / "p.png", img)
    (span,) = png_profile_chunks(withp)
    data = withp.read_bytes()
    assert span[0] == 33 and data[span[0] + 4:span[0] + 8] == b"iCCP" and data[span[1] + 4:span[1] + 8] == b"IDAT"
    jpg = tmp_path / "a.jpg"
    cv2.imwrite(str(jpg), img)
    assert png_profile_chunks(jpg) == [] and png_profile_chunks(tmp_path / "absent.png") == []
    cut = tmp_path / "cut.png"
    cut.write_bytes(data[:50])                          # cut inside the profile chunk: its header is there
    assert png_profile_chunks(cut) == [span]
    assert imread(cut) is None and cv2.imread(str(cut)) is None     # unreadable either way


@pytest.mark.parametrize("kind", ["colour", "grey", "16-bit", "alpha"])
def test_a_damaged_profile_is_silent_and_the_pixels_are_opencvs(tmp_path, capfd, kind):
    img = {"colour": _image(), "grey": _image((30, 50)), "16-bit": _image((30, 50, 3), np.uint16),
           "alpha": _image((30, 50, 4))}[kind]
    path = png_with_profile(tmp_path / "p.png", img)
    for flags in (ANY, cv2.IMREAD_COLOR, cv2.IMREAD_UNCHANGED, cv2.IMREAD_GRAYSCALE):
        ours = imread(path, flags)
        assert "libpng" not in capfd.readouterr().err
        theirs = cv2.imread(str(path), flags)
        assert "iCCP" in capfd.readouterr().err           # the warning the user no longer sees
        assert ours.dtype == theirs.dtype and np.array_equal(ours, theirs)


def test_a_sound_profile_and_exif_orientation_read_as_opencv_reads_them(tmp_path):
    Image = pytest.importorskip("PIL.Image")
    ImageCms = pytest.importorskip("PIL.ImageCms")
    srgb = ImageCms.ImageCmsProfile(ImageCms.createProfile("sRGB")).tobytes()
    exif = Image.Exif()
    exif[0x0112] = 6                                     # turned 90°: OpenCV applies it
    path = tmp_path / "turned.png"
    Image.fromarray(_image()).save(path, icc_profile=srgb, exif=exif)
    assert png_profile_chunks(path)
    for flags in (ANY, cv2.IMREAD_COLOR, cv2.IMREAD_UNCHANGED):
        assert np.array_equal(imread(path, flags), cv2.imread(str(path), flags))
    assert read_image(path).shape == (50, 30, 3)


def test_read_image_and_image_folders_say_nothing_of_a_damaged_profile(tmp_path, capfd):
    frames = tmp_path / "frames"
    frames.mkdir()
    for i in range(3):
        png_with_profile(frames / f"{i:03d}.png", _image(seed=i))
    img = read_image(frames / "000.png")
    video = [f.image for f in open_video(frames)]
    assert "libpng" not in capfd.readouterr().err
    assert len(video) == 3 and np.array_equal(img, video[0]) and np.array_equal(img, cv2.imread(str(frames / "000.png")))
    assert "invalid rendering intent" in capfd.readouterr().err       # what OpenCV alone prints


def test_scikit_images_page_png_reads_without_a_libpng_line(capfd):
    data = pytest.importorskip("skimage.data")
    page = Path(data.__file__).parent / "page.png"
    if not page.is_file():
        pytest.skip(f"{page} not installed")
    with pytest.warns(UserWarning, match="grey-scale"):
        img = read_image(page)
    assert "libpng" not in capfd.readouterr().err
    assert img.shape == (191, 384, 3) and np.array_equal(img[:, :, 0], cv2.imread(str(page), cv2.IMREAD_GRAYSCALE))


def _no_detector(monkeypatch):
    from perception_plugins import realhands
    monkeypatch.setattr(realhands, "HandDetector", lambda passes: None, raising=False)
    monkeypatch.setattr(realhands, "read_hands", lambda image, detector, **kw: ())


def _huge(kind: str, path: Path) -> Path:
    if kind == "gif":                                    # a 40-byte GIF: 3 GB in OpenCV's decoder
        path.write_bytes(b"GIF89a" + struct.pack("<HHBBB", 20000, 20000, 0, 0, 0) + b"\x2c"
                         + struct.pack("<HHHHB", 0, 0, 1, 1, 0) + b"\x08\x02\x4c\x01\x00\x3b")
    else:                                                # an extended WebP with a 20000×20000 canvas
        vp8 = b"VP8 " + struct.pack("<I", 10) + b"\x10\x0c\x00\x9d\x01\x2a\x40\x00\x40\x00"
        chunks = b"VP8X" + struct.pack("<I", 10) + b"\0\0\0\0" + struct.pack("<I", 19999)[:3] * 2 + vp8
        path.write_bytes(b"RIFF" + struct.pack("<I", 4 + len(chunks)) + b"WEBP" + chunks)
    return path


@pytest.mark.parametrize("kind", ["gif", "webp"])
def test_mirror_hands_refuses_a_huge_gif_or_webp_from_its_header(tmp_path, capsys, monkeypatch, kind):
    _no_detector(monkeypatch)
    bad = _huge(kind, tmp_path / f"huge.{kind}")
    with pytest.raises(ResourceLimitError, match="20000×20000 \\(from its header\\)"):
        read_image(bad)
    assert main(["hands", str(bad), "--json"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and f"mirror: error: {bad}: image is 20000×20000" in err
    good = tmp_path / "good.png"
    cv2.imwrite(str(good), _image((40, 40, 3)))
    assert main(["hands", str(bad), str(good), "--json"]) == 2    # in a batch: a warning, the others read
    out, err = capsys.readouterr()
    assert out.count("\n") == 1 and str(good) in out and err.startswith("mirror: warning: ") and str(bad) in err


def test_a_hand_label_stays_inside_the_image_at_every_edge():
    from perception_plugins.realhands.cli import label_origin
    w, h, tw, th = 200, 120, 90, 12
    for box in [(0, 0, 30, 30), (190, 40, 199, 60), (150, 0, 199, 10), (0, 100, 20, 119), (185, 105, 199, 119),
                (60, 50, 80, 70)]:
        tx, ty = label_origin(box, (tw, th), (w, h))
        assert 0 <= tx and tx + tw + 2 < w and 0 <= ty - th - 2 and ty + 2 < h, box   # the filled label box
    assert label_origin((60, 50, 80, 70), (tw, th), (w, h)) == (60, 46)               # room above: unchanged


def test_a_hand_at_the_right_edge_is_drawn_with_its_whole_label(tmp_path):
    from perception_plugins.realhands import HandReading
    from perception_plugins.realhands.cli import draw_hands
    from perception_plugins.realhands.detect import DetectedHand
    from reasoner.observations import Hand
    image = np.zeros((120, 200, 3), np.uint8)
    hand = DetectedHand(Hand.RIGHT, (194, 50, 199, 70), None, None, 0.9, 1, "pose")    # label "RH", no grasp
    out = cv2.imread(str(draw_hands(image, [HandReading(hand, None)], tmp_path / "drawn.png")))
    (tw, _), _ = cv2.getTextSize("RH", cv2.FONT_HERSHEY_SIMPLEX, 0.4, 1)
    label = np.all(out == (0, 128, 255), axis=2)          # the right hand's colour: box and label background
    columns = np.flatnonzero(label[:50].any(axis=0))       # above the box: the label alone
    assert columns.size and columns[-1] < 200 and columns[-1] - columns[0] + 1 >= tw + 3


def test_a_video_given_as_an_image_is_told_where_videos_go(tmp_path, capsys, monkeypatch):
    from perception_plugins.video import write_video
    clip = write_video(tmp_path / "clip.avi", [np.full((48, 64, 3), i * 40, np.uint8) for i in range(5)])
    with pytest.raises(PerceptionError, match=r"a video \(5 frames\), not an image: `mirror observe"):
        read_image(clip)
    text = tmp_path / "notes.avi"
    text.write_text("not a video either\n")
    with pytest.raises(PerceptionError, match="not an image file OpenCV can read"):
        read_image(text)
    _no_detector(monkeypatch)
    assert main(["hands", str(clip)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and "mirror observe" in err


def test_the_size_limit_is_said_in_pixels_and_as_a_square(tmp_path):
    from perception_plugins.video import MAX_PIXELS, PIXEL_LIMIT
    assert PIXEL_LIMIT == f"{MAX_PIXELS} pixels (4096×4096)"
    with pytest.raises(ResourceLimitError, match=r"limit of 16777216 pixels \(4096×4096\): downscale it"):
        read_image(_huge("gif", tmp_path / "huge.gif"))

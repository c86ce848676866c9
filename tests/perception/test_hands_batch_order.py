"""`mirror hands` over several images (issue 23, the first hour): each image's warnings come with
that image. A bad file's warning (found by the up-front check) was printed before every result,
so camera.png's grey-scale warning came after the later images' warnings."""
from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[2]

# the detector is stood in for (its result is not what is tested: the order of the lines is)
_DRIVER = textwrap.dedent("""
    import sys
    import perception_plugins.realhands as realhands
    from reasoner.cli import main

    class Detector:
        def __init__(self, passes):
            pass
    realhands.HandDetector = Detector
    realhands.read_hands = lambda image, detector, grasp_from=None: ()
    sys.exit(main(["hands", *sys.argv[1:]]))
""")


def test_each_images_warnings_come_with_it(tmp_path):
    grey, colour, text, empty = (tmp_path / n for n in ("grey.png", "colour.png", "text.jpg", "empty.jpg"))
    cv2.imwrite(str(grey), np.full((120, 160), 90, np.uint8))
    cv2.imwrite(str(colour), np.full((120, 160, 3), (40, 90, 200), np.uint8))
    text.write_text("hello world\n", encoding="utf-8")
    empty.write_bytes(b"")
    done = subprocess.run([sys.executable, "-c", _DRIVER, str(grey), str(text), str(colour), str(empty)], check=False,
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=ROOT, timeout=300)
    assert done.returncode == 2
    lines = [line for line in done.stdout.splitlines() if "plugin 'replay' skipped" not in line
             and not line.startswith("  ")]     # (a registry note of this environment, its source line)
    assert [line.split(": ")[:2] for line in lines] == [
        ["mirror", "warning"], [str(grey), "0 hands"], ["mirror", "warning"], [str(colour), "0 hands"],
        ["mirror", "warning"]]
    assert f"{grey}: grey-scale image" in lines[0] and f"{text}: not an image" in lines[2] and str(empty) in lines[4]

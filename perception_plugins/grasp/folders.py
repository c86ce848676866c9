"""User-supplied training images: one folder per class (``root/<class>/*.png|jpg|...``)."""
from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from reasoner.errors import PerceptionError

from ..video import check_image_file, imread

SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".ppm", ".pgm")


def load_image_folder(root, size: int, grey: bool, classes=None) -> tuple[np.ndarray, list[str], tuple[str, ...]]:
    """Images resized to ``size``×``size`` (grey (N,S,S) or BGR (N,S,S,3) uint8), their labels
    (the folder names) and the class tuple. ``classes`` restricts and orders the folders; a
    missing or empty class folder and an unreadable image are errors naming the path."""
    root = Path(root)
    if not root.is_dir():
        raise PerceptionError("not a folder (expected one sub-folder per class)", source=str(root))
    folders = sorted(p for p in root.iterdir() if p.is_dir() and not p.name.startswith("."))
    if classes is not None:
        by_name = {p.name: p for p in folders}
        missing = [c for c in classes if c not in by_name]
        if missing:
            raise PerceptionError(f"no folder for class(es) {', '.join(missing)}", source=str(root))
        folders = [by_name[c] for c in classes]
    if not folders:
        raise PerceptionError("no class folders", source=str(root))
    images, labels = [], []
    for folder in folders:
        files = sorted(f for f in folder.iterdir() if f.suffix.lower() in SUFFIXES)
        if not files:
            raise PerceptionError(f"class folder {folder.name!r} has no images ({', '.join(SUFFIXES)})",
                                  source=str(folder))
        for f in files:
            check_image_file(f)
            img = imread(f, cv2.IMREAD_GRAYSCALE if grey else cv2.IMREAD_COLOR)   # (no libpng iCCP line)
            if img is None:
                raise PerceptionError("unreadable image", source=str(f))
            images.append(cv2.resize(img, (size, size), interpolation=cv2.INTER_AREA))
            labels.append(folder.name)
    return np.stack(images), labels, tuple(f.name for f in folders)

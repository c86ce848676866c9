"""Where plugins keep what they compute once and read back (trained models, corpus counts): the one
rule, ``$MIRROR_CACHE/<part>`` when ``MIRROR_CACHE`` is set and not empty, else
``~/.cache/mirror/<part>``. Callers create the folder when they write (then ``reasoner.fileio.atomic_write`` the file)
and treat a file they cannot read back as absent."""
from __future__ import annotations

import hashlib
import os
from importlib import metadata
from pathlib import Path

__all__ = ["source_key", "user_cache_dir"]


def user_cache_dir(part: str) -> Path:
    """The cache folder of ``part`` (one path component, e.g. ``"realhands"``); not created here."""
    if not part or part in (".", "..") or "/" in part or os.sep in part:
        raise ValueError(f"cache part must be one folder name, got {part!r}")
    base = os.environ.get("MIRROR_CACHE") or os.path.join(os.path.expanduser("~"), ".cache", "mirror")
    return Path(base) / part


def source_key(header: str, root: Path, files, libraries) -> str:
    """sha256 of what a cached artefact is computed from: ``header`` (its kind and parameters), each
    of ``files`` (paths relative to ``root``: name and bytes) and the installed versions of
    ``libraries`` (``absent`` when not installed), so that a change to any of them is a new key."""
    h = hashlib.sha256(f"{header}\n".encode())
    for rel in files:
        h.update(rel.encode() + b"\0" + (Path(root) / rel).read_bytes() + b"\0")
    for lib in libraries:
        try:
            version = metadata.version(lib)
        except metadata.PackageNotFoundError:
            version = "absent"
        h.update(f"{lib}={version}\n".encode())
    return h.hexdigest()

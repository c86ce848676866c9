"""Where plugins keep what they compute once and read back (trained models, corpus counts): the one
rule, ``$MIRROR_CACHE/<part>`` when ``MIRROR_CACHE`` is set and not empty, else
``~/.cache/mirror/<part>``. Callers create the folder when they write (then ``reasoner.fileio.atomic_write`` the file)
and treat a file they cannot read back as absent."""
from __future__ import annotations

import os
from pathlib import Path

__all__ = ["user_cache_dir"]


def user_cache_dir(part: str) -> Path:
    """The cache folder of ``part`` (one path component, e.g. ``"realhands"``); not created here."""
    if not part or part in (".", "..") or "/" in part or os.sep in part:
        raise ValueError(f"cache part must be one folder name, got {part!r}")
    base = os.environ.get("MIRROR_CACHE") or os.path.join(os.path.expanduser("~"), ".cache", "mirror")
    return Path(base) / part

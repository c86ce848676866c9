"""Batch observation and learning beyond one machine (local processes or Ray), and the tree
bank at scale (SQLite or PostgreSQL). Ray and psycopg are imported only when used."""
from __future__ import annotations

from .observe import BatchReport, ClipOutcome, ClipTask, clip_key, observe_clip, read_result, run_batch
from .treebank_db import QueryAnswer, TreeBankDB, open_treebank

__all__ = ["run_batch", "observe_clip", "clip_key", "read_result", "ClipTask", "ClipOutcome",
           "BatchReport", "TreeBankDB", "QueryAnswer", "open_treebank", "register"]


def register(subparsers) -> None:
    from .cli import register as _register
    _register(subparsers)

"""Shared argument handling of the perception evaluators (``mirror evaluate consequences|lab``)."""
from __future__ import annotations

from pathlib import Path

from reasoner.errors import PerceptionError


def read_evaluator_args(parser, argv: list[str], who: str):
    """Parse ``VIDEO GROUND_TRUTH`` pairs, ``--tolerance`` and ``--option KEY=VALUE``; every
    problem is a ``PerceptionError`` prefixed ``evaluate <who>:``. Returns (args, options, pairs)."""
    def fail(message):
        raise PerceptionError(f"evaluate {who}: {message}")
    parser.error = fail  # type: ignore[method-assign]
    args = parser.parse_args(argv)
    if len(args.pairs) % 2:
        fail("give VIDEO GROUND_TRUTH pairs")
    if args.tolerance < 0:
        fail(f"tolerance must be >= 0, got {args.tolerance}")
    options = {}
    for item in args.option:
        if "=" not in item:
            fail(f"option {item!r} is not KEY=VALUE")
        key, value = item.split("=", 1)
        options[key] = value
    pairs = [(Path(args.pairs[i]), Path(args.pairs[i + 1])) for i in range(0, len(args.pairs), 2)]
    return args, options, pairs

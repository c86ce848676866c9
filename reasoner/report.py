"""A static, offline HTML report of an episode: frames, timeline, trees, meanings, facts, plan, robot.

Pure Python (no templates engine, no JavaScript libraries): the page is one ``index.html``
beside the image files it names, readable in any browser without a network. Trees are drawn as
inline SVG. A tiny inline script records image-load and script errors in ``data-errors`` on the
``<body>`` so that a headless browser test can check that the page loaded cleanly.
"""
from __future__ import annotations

import html
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Sequence

from .fileio import atomic_write

__all__ = ["Section", "forest_svg", "forests_svg_document", "timeline_svg", "tree_svg", "write_report"]

_STYLE = """
body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;color:#222;line-height:1.4}
h1{font-size:1.6em} h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:.5em 0} td,th{border:1px solid #ddd;padding:.25em .6em;text-align:left;vertical-align:top}
code,pre{font-family:ui-monospace,monospace;font-size:.9em} pre{background:#f6f6f6;padding:.6em;overflow-x:auto}
.frames{display:flex;flex-wrap:wrap;gap:.6em} figure{margin:0} figcaption{font-size:.8em;color:#555}
.hidden{color:#8a2be2} .observed{color:#05642e} .step{margin:.8em 0}
svg text{font-family:ui-monospace,monospace;font-size:11px}
"""
_SCRIPT = """
document.body.dataset.errors = "0";
window.addEventListener("error", function(e){document.body.dataset.errors = String(Number(document.body.dataset.errors) + 1);}, true);
"""


@dataclass(frozen=True)
class Section:
    """One section of the page: an ``id`` (for links and tests), a title and HTML content."""
    id: str
    title: str
    html: str


def esc(text: object) -> str:
    return html.escape(str(text), quote=True)


# ---------------------------------------------------------------------------- trees

def _layout(tree, x0: float, depth: int, out: list, edges: list, dx: float = 70.0) -> tuple[float, float]:
    """Place ``tree``'s nodes (leaves evenly spaced, parents centred); returns (width, centre x)."""
    stack = [(tree, depth, None)]
    # iterative post-order: compute widths bottom-up
    order, widths = [], {}
    while stack:
        node, d, parent = stack.pop()
        order.append((node, d, parent))
        if not isinstance(node, str):
            for child in node.children:
                stack.append((child, d + 1, id(node)))
    for node, d, _ in reversed(order):
        if isinstance(node, str) or not node.children:
            widths[id(node)] = dx
        else:
            widths[id(node)] = sum(widths[id(c)] for c in node.children)
    # top-down placement
    positions = {}
    stack = [(tree, depth, x0)]
    while stack:
        node, d, left = stack.pop()
        w = widths[id(node)]
        cx = left + w / 2
        label = node if isinstance(node, str) else (f"{node.label}.{node.id}" if getattr(node, "id", None) else node.label)
        positions[id(node)] = (cx, d)
        out.append((cx, d, label, isinstance(node, str)))
        if not isinstance(node, str):
            child_left = left
            for child in node.children:
                edges.append((id(node), id(child)))
                stack.append((child, d + 1, child_left))
                child_left += widths[id(child)]
    return widths[id(tree)], positions


def _forest_parts(trees: Sequence, x0: float, y0: float, dy: float) -> tuple[list[str], float, float]:
    """SVG elements drawing ``trees`` side by side from (x0, y0); with the width and height used."""
    nodes, edges, positions, x = [], [], {}, x0
    for tree in trees:
        w, pos = _layout(tree, x, 0, nodes, edges)
        positions.update(pos)
        x += w + 20
    if not nodes:
        return [], 0.0, 0.0
    height = (max(d for _, d, _, _ in nodes) + 1) * dy + 10
    parts = []
    for a, b in edges:
        (x1, d1), (x2, d2) = positions[a], positions[b]
        parts.append(f'<line x1="{x1:.1f}" y1="{y0 + d1 * dy + 22:.1f}" x2="{x2:.1f}" y2="{y0 + d2 * dy + 10:.1f}" stroke="#999"/>')
    for cx, d, label, leaf in nodes:
        colour = "#05642e" if leaf else "#1a4f8b"
        parts.append(f'<text x="{cx:.1f}" y="{y0 + d * dy + 18:.1f}" text-anchor="middle" fill="{colour}">{esc(label)}</text>')
    return parts, x - x0, height


def forest_svg(trees: Sequence, dy: float = 42.0) -> str:
    """An SVG drawing of a forest (a sequence of MACFG trees), side by side."""
    parts, width, height = _forest_parts(trees, 10.0, 0.0, dy)
    if not parts:
        return "<p><em>(empty forest)</em></p>"
    return (f'<svg xmlns="http://www.w3.org/2000/svg" width="{width + 10:.0f}" height="{height:.0f}" role="img">'
            + "".join(parts) + "</svg>")


def forests_svg_document(steps: Sequence[tuple[str, Sequence]], dy: float = 42.0) -> str:
    """A standalone SVG file (no graphviz) of a forest sequence: per step its caption (e.g. the
    observation) and the forest after it, one below the other."""
    parts, y, width = [], 10.0, 200.0
    for caption, trees in steps:
        parts.append(f'<text x="10" y="{y + 12:.1f}" class="caption">{esc(caption)}</text>')
        y += 20
        drawn, w, h = _forest_parts(trees, 10.0, y, dy)
        if not drawn:
            drawn, h = [f'<text x="10" y="{y + 14:.1f}" class="caption">(empty forest)</text>'], 24.0
        parts.extend(drawn)
        width, y = max(width, w + 20), y + h + 14
    return ('<?xml version="1.0" encoding="UTF-8"?>\n'
            f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0f}" height="{y:.0f}" role="img" '
            f'font-family="monospace" font-size="11">'
            '<style>.caption{font-family:sans-serif;font-size:12px;fill:#333}</style>'
            f'<rect width="100%" height="100%" fill="white"/>' + "".join(parts) + "</svg>\n")


def tree_svg(tree) -> str:
    return forest_svg([tree])


# ---------------------------------------------------------------------------- timeline

def timeline_svg(rows: Sequence[tuple[str, Sequence[tuple[int, int, str]]]], frames: int, width: int = 1000) -> str:
    """Horizontal bars per row (``(row name, [(start, end, label), ...])``) over ``frames``."""
    left, row_h = 150, 26
    scale = (width - left - 10) / max(frames, 1)
    height = row_h * len(rows) + 30
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" role="img">']
    palette = ["#4e79a7", "#f28e2b", "#59a14f", "#e15759", "#76b7b2", "#edc948", "#b07aa1"]
    for r, (name, spans) in enumerate(rows):
        y = r * row_h + 5
        parts.append(f'<text x="5" y="{y + 15}">{esc(name)}</text>')
        for k, (start, end, label) in enumerate(spans):
            x0, w = left + start * scale, max((end - start + 1) * scale, 3)
            parts.append(f'<rect x="{x0:.1f}" y="{y}" width="{w:.1f}" height="{row_h - 6}" fill="{palette[k % len(palette)]}" opacity="0.8">'
                         f'<title>{esc(label)} [{start}–{end}]</title></rect>')
            parts.append(f'<text x="{x0 + 2:.1f}" y="{y + 14}" fill="#fff">{esc(label)}</text>')
    y = row_h * len(rows) + 20
    for f in range(0, frames + 1, max(1, frames // 10)):
        parts.append(f'<text x="{left + f * scale:.1f}" y="{y}" fill="#777">{f}</text>')
    parts.append("</svg>")
    return "".join(parts)


# ---------------------------------------------------------------------------- page

def image(path: Path, base: Path, caption: str = "", width: int | None = None) -> str:
    rel = os.path.relpath(path, base)
    w = f' width="{width}"' if width else ""
    cap = f"<figcaption>{esc(caption)}</figcaption>" if caption else ""
    return f'<figure><img src="{esc(rel)}" alt="{esc(caption or rel)}"{w}>{cap}</figure>'


def table(header: Sequence[str], rows: Iterable[Sequence[object]]) -> str:
    head = "".join(f"<th>{esc(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{c if isinstance(c, _Raw) else esc(c)}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


class _Raw(str):
    """Text already in HTML (not escaped again by ``table``)."""


def raw(text: str) -> _Raw:
    return _Raw(text)


def write_report(path: Path, title: str, intro: str, sections: Sequence[Section]) -> Path:
    """Write the page atomically; returns its path."""
    nav = " · ".join(f'<a href="#{esc(s.id)}">{esc(s.title)}</a>' for s in sections)
    body = "".join(f'<section id="{esc(s.id)}"><h2>{esc(s.title)}</h2>{s.html}</section>' for s in sections)
    page = (f"<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>{esc(title)}</title>"
            f"<style>{_STYLE}</style></head><body><script>{_SCRIPT}</script><h1>{esc(title)}</h1>"
            f"<p>{intro}</p><nav>{nav}</nav>{body}</body></html>\n")
    return atomic_write(path, page)

"""The end-to-end demo and its offline report page, checked in headless Chromium."""
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from reasoner import report as rp
from reasoner.demo import triplet_scores, with_partners
from reasoner.observations import Triplet

ROOT = Path(__file__).resolve().parents[2]
ARTIFACTS = ROOT / "test-artifacts"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
SECTIONS = ["frames", "timeline", "trees", "semantics", "deduction", "plan", "robot"]


def chromium(url: str, *extra: str) -> str:
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync"]
    profile = Path(ARTIFACTS / "chromium-profile")
    r = subprocess.run([CHROMIUM, *flags, f"--user-data-dir={profile}", "--virtual-time-budget=5000", *extra, url],
                       capture_output=True, text=True, timeout=120)
    return r.stdout


def T(s, a, p, start, end=None):
    return Triplet(subject=s, action=a, patient=p, start=start, end=start if end is None else end)


def test_scoring_rule():
    truth = with_partners([T("LeftHand", "Grasp", "Knife", 20), T("Knife", "Cut", "Cucumber", 50, 75)])
    assert [str(t) for t in truth][-1] == "Knife FinishedCut Cucumber" and truth[-1].start == 75
    found = [T("LeftHand", "Grasp", "Knife", 30), T("Knife", "Cut", "Cucumber", 33, 84),
             T("Knife", "FinishedCut", "Cucumber", 84), T("RightHand", "Grasp", "Knife", 30)]
    assert triplet_scores(found, truth) == (3, 4, 3)
    assert triplet_scores([T("LeftHand", "Grasp", "Knife", 36)], truth) == (0, 1, 3)


def test_report_escapes_and_draws_trees(tmp_path):
    from reasoner.macfg import parse_tree
    tree = parse_tree("(HP (H LeftHand) (AP (A Grasp1) (O Knife)))")
    svg = rp.forest_svg([tree])
    assert svg.startswith("<svg") and svg.count("<text") == 8 and svg.count("<line") == 7
    page = rp.write_report(tmp_path / "index.html", "t <&>", "intro",
                           [rp.Section("a", "A & B", rp.table(["x"], [["<script>"]]))])
    text = page.read_text()
    assert "&lt;script&gt;" in text and "<script>alert" not in text and 'id="a"' in text


@pytest.mark.slow
@pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium package is not installed")
def test_demo_end_to_end_and_page_in_headless_chromium(tmp_path):
    out = tmp_path / "demo-out"
    r = subprocess.run([sys.executable, "-m", "reasoner.demo", "--out", str(out)], capture_output=True, text=True,
                       timeout=900, cwd=ROOT)
    assert r.returncode == 0, r.stderr + r.stdout
    for stage in ("generate", "perceive", "parse", "deduce", "plan", "execute"):
        assert re.search(rf"\[\d/6 .*\] {stage}:", r.stdout), stage
    assert "cut(knife,cucumber) -> divided(cucumber)" in r.stdout
    assert "[hidden:" in r.stdout and "all commands succeeded" in r.stdout
    page = out / "index.html"
    html = page.read_text()
    for src in re.findall(r'<img src="([^"]+)"', html):
        assert (out / src).exists(), src
    dom = chromium(page.as_uri(), "--dump-dom")
    assert 'data-errors="0"' in dom, "the page reported load errors"
    for section in SECTIONS:
        assert f'<section id="{section}">' in dom, section
    ARTIFACTS.mkdir(exist_ok=True)
    shot = ARTIFACTS / "demo-report.png"
    chromium(page.as_uri(), "--window-size=1200,3000", f"--screenshot={shot}")
    assert shot.exists() and shot.stat().st_size > 10_000

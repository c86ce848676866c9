"""The committed label files of real photographs (benchmarks/realdata_extra.tsv, the development
set's extra photographs, and benchmarks/realdata_heldout.tsv, realdata_heldout2.tsv, realdata_heldout3.tsv and
realdata_heldout4.tsv, the held-out sets) and benchmarks/realdata_rebuild.py, which rebuilds their folders from the
repositories' snapshots.

Only labels and bytes are checked here: no detector runs on the held-out images (they measure,
once, what was tuned on the others)."""
from __future__ import annotations

import hashlib
import importlib.util
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from perception_plugins.realhands.evaluate import read_manifest, repository

ROOT = Path(__file__).resolve().parents[2]
SHARED = ROOT.parent / "shared"
EXTRA = ROOT / "benchmarks" / "realdata_extra.tsv"
HELDOUT = ROOT / "benchmarks" / "realdata_heldout.tsv"
HELDOUT2 = ROOT / "benchmarks" / "realdata_heldout2.tsv"
HELDOUT3 = ROOT / "benchmarks" / "realdata_heldout3.tsv"
HELDOUT4 = ROOT / "benchmarks" / "realdata_heldout4.tsv"
SETS = {"extra": (EXTRA, SHARED / "realdata_extra"), "heldout": (HELDOUT, SHARED / "realdata_heldout"),
        "heldout2": (HELDOUT2, SHARED / "realdata_heldout2"), "heldout3": (HELDOUT3, SHARED / "realdata_heldout3"),
        "heldout4": (HELDOUT4, SHARED / "realdata_heldout4")}
SCRIPT = ROOT / "benchmarks" / "realdata_rebuild.py"
MIRROR = Path("/work/.mirror")
#: ../shared/realdata/MANIFEST.tsv's columns; the committed label files add commit and sha256
MANIFEST_COLUMNS = ["file", "source_repo", "path_in_repo", "license", "license_class", "realism", "n_hands",
                    "hand_grasps_object", "objects", "grasp_kind", "action", "viewpoint", "description",
                    "label_confidence", "notes"]
#: the repositories of the development photographs (MANIFEST.tsv, realdata_extra.tsv)
DEVELOPMENT_REPOS = {"open-mmlab/mmpose", "google-ai-edge/mediapipe-samples", "facebookresearch/ContactPose",
                     "facebookresearch/sam2"}


def _rows(path: Path) -> list[dict[str, str]]:
    lines = [line for line in path.read_text(encoding="utf-8").splitlines() if not line.startswith("#")]
    header = lines[0].split("\t")
    return [dict(zip(header, line.split("\t"), strict=True)) for line in lines[1:] if line.strip()]


def _script():
    """benchmarks/realdata_rebuild.py as a module (registered first: its dataclasses look it up)."""
    if "realdata_rebuild" not in sys.modules:
        spec = importlib.util.spec_from_file_location("realdata_rebuild", SCRIPT)
        module = importlib.util.module_from_spec(spec)
        sys.modules["realdata_rebuild"] = module
        spec.loader.exec_module(module)
    return sys.modules["realdata_rebuild"]


@pytest.mark.parametrize("name", sorted(SETS))
def test_label_file_has_the_manifest_columns_plus_commit_and_sha256(name):
    labels, folder = SETS[name]
    header = next(line for line in labels.read_text(encoding="utf-8").splitlines() if not line.startswith("#"))
    assert header.split("\t") == MANIFEST_COLUMNS[:3] + ["commit", "sha256"] + MANIFEST_COLUMNS[3:]
    rows = _rows(labels)
    photos = read_manifest(folder, labels)                  # the reader bench_real.py uses; folder need not exist
    assert len(photos) == len(rows)
    files = [r["file"] for r in rows]
    assert len(set(files)) == len(files) and all(f.startswith("images/") and ".." not in f for f in files)
    assert len({r["sha256"] for r in rows}) == len(rows)    # no image twice under two names
    for r in rows:
        assert re.fullmatch(r"[0-9a-f]{40}", r["commit"]), r["file"]
        assert re.fullmatch(r"[0-9a-f]{64}", r["sha256"]), r["file"]
        assert re.fullmatch(r"[\w.-]+/[\w.-]+", r["source_repo"]) and r["path_in_repo"], r["file"]
        assert r["license"].strip() and r["license_class"].strip() and r["label_confidence"].strip(), r["file"]
        assert r["hand_grasps_object"].split(" ")[0] in {"yes", "no", "uncertain"}, r["file"]
        if r["hand_grasps_object"].startswith("yes"):       # a holding row says its kind (or why not)
            assert r["grasp_kind"].split(" ")[0] in {"power", "precision", "uncertain"}, r["file"]
        else:
            assert r["grasp_kind"].startswith("n/a"), r["file"]
    assert any(p.hands == 0 for p in photos)               # photos without a hand: false alarms count


@dataclass(frozen=True)
class HeldOutRules:
    """What a held-out set was built to: its size, the sets made before it (none of whose repositories or
    images it may use), the largest share one repository may have, and how many photos hold / do not hold
    and show a power / a precision grip at least."""
    photos: int
    hands: int
    earlier: tuple[str, ...]
    repos: int = 3
    max_share: float | None = None
    held: int = 1
    not_held: int = 1
    power: int = 1
    precision: int = 1


#: set 1: none of the development set's repositories; set 2 (built after set 1 was scored): none of set 1's either;
#: set 3 (built after both were scored and looked at): none of any set's, at least 8 precision grips; set 4 (built after
#: set 3 was scored): none of any set's, no repository over a quarter, at least 10 power grips (10 precision were aimed
#: for, 9 found: the rule says what the set holds)
HELDOUT_RULES = {
    "heldout": HeldOutRules(30, 40, ("extra",), max_share=1 / 3, held=15, not_held=10, power=5, precision=5),
    "heldout2": HeldOutRules(20, 25, ("extra", "heldout")),
    "heldout3": HeldOutRules(35, 50, ("extra", "heldout", "heldout2"), repos=6, max_share=0.30, held=15, not_held=15,
                             power=8, precision=8),
    "heldout4": HeldOutRules(40, 100, ("extra", "heldout", "heldout2", "heldout3"), repos=8, max_share=0.25, held=20,
                             not_held=15, power=10, precision=9),
}


@pytest.mark.parametrize("name", sorted(HELDOUT_RULES))
def test_heldout_set_is_fresh_varied_and_from_repositories_of_no_earlier_set(name):
    rules = HELDOUT_RULES[name]
    labels, folder = SETS[name]
    photos = read_manifest(folder, labels)
    repos = {repository(p.source) for p in photos}
    assert len(photos) >= rules.photos and sum(p.hands for p in photos) >= rules.hands
    assert len(repos) >= rules.repos and not repos & DEVELOPMENT_REPOS
    earlier = [r for e in rules.earlier for r in _rows(SETS[e][0])]
    assert not repos & {r["source_repo"] for r in earlier}
    if rules.max_share is not None:                         # a few from many, not many from one
        per_repo = {r: sum(repository(p.source) == r for p in photos) for r in repos}
        assert max(per_repo.values()) <= int(len(photos) * rules.max_share)
    assert sum(p.holding is True for p in photos) >= rules.held
    assert sum(p.holding is False for p in photos) >= rules.not_held
    kinds = [p.grasp_class for p in photos if p.holding]
    assert kinds.count("power") >= rules.power and kinds.count("precision") >= rules.precision
    digests = {r["sha256"] for r in _rows(labels)}
    assert not digests & {r["sha256"] for r in earlier}
    manifest = SHARED / "realdata" / "MANIFEST.tsv"
    if manifest.is_file():                                  # no development photo again (by name and by bytes)
        dev = SHARED / "realdata"
        assert not {Path(p.file).name for p in photos} & {Path(p.file).name for p in read_manifest(dev)}
        dev_digests = {hashlib.sha256(f.read_bytes()).hexdigest() for f in (dev / "images").iterdir() if f.is_file()}
        assert not digests & dev_digests


def test_no_image_is_in_two_sets():
    """Every label file's images against every other's, by bytes (the rebuild refuses such a row too)."""
    seen: dict[str, str] = {}
    for name in sorted(SETS):
        for r in _rows(SETS[name][0]):
            assert r["sha256"] not in seen, f"{name} {r['file']} is {seen.get(r['sha256'])}"
            seen[r["sha256"]] = f"{name} {r['file']}"


@pytest.mark.parametrize("name", sorted(SETS))
def test_images_are_the_files_their_labels_name(name):
    labels, folder = SETS[name]
    if not folder.is_dir():
        pytest.skip(f"{folder} not present (python benchmarks/realdata_rebuild.py {labels.name} {folder} rebuilds it)")
    for r in _rows(labels):
        path = folder / r["file"]
        assert path.is_file(), path
        assert hashlib.sha256(path.read_bytes()).hexdigest() == r["sha256"], path


@pytest.mark.parametrize("name", sorted(SETS))
def test_rebuild_from_the_snapshots_gives_the_labelled_bytes(name, tmp_path):
    labels, _ = SETS[name]
    repos = {r["source_repo"] for r in _rows(labels)}
    absent = sorted(r for r in repos if not (MIRROR / r.replace("/", "+") / "repo").is_dir())
    if absent or shutil.which("git") is None:
        pytest.skip(f"snapshots not under {MIRROR} ({', '.join(absent) or 'git missing'}): fetch them to rebuild")
    done = _script().rebuild(labels, tmp_path / name, MIRROR)
    assert done.files == done.written == len(_rows(labels)) and done.repositories == len(repos)
    for r in _rows(labels):
        assert hashlib.sha256((tmp_path / name / r["file"]).read_bytes()).hexdigest() == r["sha256"]
    again = _script().rebuild(labels, tmp_path / name, MIRROR)    # what is there already is left alone
    assert again.written == 0


# --- the rebuild script's errors, on a snapshot made here -------------------------------------------

HEADER = "\t".join(MANIFEST_COLUMNS[:3] + ["commit", "sha256"] + MANIFEST_COLUMNS[3:])
PHOTO = b"\xff\xd8\xff\xe0 not really a jpeg, bytes are bytes\n"


@pytest.fixture
def snapshot(tmp_path):
    """A mirror holding ``someone/photos`` (a bare git directory, as ``fetch`` leaves it) with one
    committed file ``pics/a.jpg``; returns (mirror, commit)."""
    if shutil.which("git") is None:
        pytest.skip("git is not installed")
    work = tmp_path / "work"
    (work / "pics").mkdir(parents=True)
    (work / "pics" / "a.jpg").write_bytes(PHOTO)
    env = ["-c", "user.name=t", "-c", "user.email=t@t", "-c", "init.defaultBranch=main", "-c", "commit.gpgsign=false"]
    for cmd in (["init", "-q"], ["add", "pics/a.jpg"], ["commit", "-q", "-m", "a photo"]):
        subprocess.run(["git", *env, *cmd], cwd=work, check=True, capture_output=True)
    commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=work, check=True, capture_output=True,
                            text=True).stdout.strip()
    mirror = tmp_path / "mirror"
    subprocess.run(["git", "clone", "-q", "--bare", str(work), str(mirror / "someone+photos" / "repo")], check=True,
                   capture_output=True)
    return mirror, commit


def _label_file(tmp_path, *rows: str) -> Path:
    path = tmp_path / "labels.tsv"
    path.write_text("# a comment\n" + HEADER + "\n" + "".join(r + "\n" for r in rows), encoding="utf-8")
    return path


def _row(file="images/a.jpg", repo="someone/photos", path="pics/a.jpg", commit="", sha=None) -> str:
    sha = hashlib.sha256(PHOTO).hexdigest() if sha is None else sha
    rest = ["MIT", "permissive", "real photo", "1", "no", "none", "n/a", "none", "front", "a hand", "high", ""]
    return "\t".join([file, repo, path, commit, sha, *rest])


def _run(capsys, labels, folder, mirror) -> tuple[int, str, str]:
    rc = _script().main([str(labels), str(folder), "--mirror", str(mirror)])
    out, err = capsys.readouterr()
    return rc, out, err


def test_rebuild_writes_the_checked_file(tmp_path, snapshot, capsys):
    mirror, commit = snapshot
    labels = _label_file(tmp_path, _row(commit=commit))
    rc, out, err = _run(capsys, labels, tmp_path / "out", mirror)
    assert rc == 0 and err == "" and "1 files from 1 repositories (1 written" in out
    assert (tmp_path / "out" / "images" / "a.jpg").read_bytes() == PHOTO


BAD_ROWS = [
    pytest.param(lambda c: _row(commit=c, sha="0" * 64),
                 (r"labels\.tsv:3: images/a\.jpg: someone/photos .* has sha256 [0-9a-f]{64}, "
                  r"the label file says 0{64} \(a different file: nothing written\)"), id="sha256-mismatch"),
    pytest.param(lambda c: _row(commit=c, repo="nobody/absent"),
                 (r"labels\.tsv:3: no snapshot of nobody/absent at .* "
                  r"\(bring it with the fetch tool: github:nobody/absent\)"), id="no-snapshot"),
    pytest.param(lambda c: _row(commit="a" * 40),
                 r"labels\.tsv:3: commit aaaaaaaaaaaa is not in the snapshot of someone/photos", id="commit-absent"),
    pytest.param(lambda c: _row(commit=c, path="pics/b.jpg"),
                 r"labels\.tsv:3: pics/b\.jpg is not in commit [0-9a-f]{12} of someone/photos", id="path-absent"),
    pytest.param(lambda c: _row(commit="1234"),
                 r"labels\.tsv:3: commit '1234' of images/a\.jpg is not 40 hexadecimal digits", id="bad-commit"),
    pytest.param(lambda c: _row(commit=c, sha="abc"),
                 r"labels\.tsv:3: sha256 'abc' of images/a\.jpg is not 64 hexadecimal digits", id="bad-sha256"),
    pytest.param(lambda c: _row(commit=c, file="../../etc/x.jpg"),
                 r"labels\.tsv:3: file '\.\./\.\./etc/x\.jpg' is not a relative path under images/", id="unsafe-file"),
    pytest.param(lambda c: _row(commit=c, repo="not a repo"),
                 r"labels\.tsv:3: source_repo 'not a repo' is not owner/name", id="bad-repo"),
    pytest.param(lambda c: _row(commit=c) + "\textra",
                 r"labels\.tsv:3: 18 fields where the header has 17", id="extra-field"),
]


@pytest.mark.parametrize("row, message", BAD_ROWS)
def test_a_bad_row_is_one_error_line_and_nothing_is_written(tmp_path, snapshot, capsys, row, message):
    mirror, commit = snapshot
    good = _row(file="images/good.jpg", commit=commit)
    labels = _label_file(tmp_path, row(commit), good)          # the good row after the bad one: not written either
    rc, out, err = _run(capsys, labels, tmp_path / "out", mirror)
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("realdata_rebuild: error: "), err
    assert re.search(message, err), err
    assert not (tmp_path / "out").exists()


def test_a_file_named_twice_and_a_missing_column_are_refused(tmp_path, snapshot, capsys):
    mirror, commit = snapshot
    labels = _label_file(tmp_path, _row(commit=commit), _row(commit=commit))
    rc, _, err = _run(capsys, labels, tmp_path / "out", mirror)
    assert rc == 2 and "labels.tsv:4: images/a.jpg is named twice (first on line 3)" in err
    manifest = tmp_path / "MANIFEST.tsv"                        # MANIFEST.tsv's own columns: no commit, no sha256
    manifest.write_text("\t".join(MANIFEST_COLUMNS) + "\n", encoding="utf-8")
    rc, _, err = _run(capsys, manifest, tmp_path / "out", mirror)
    assert rc == 2 and "MANIFEST.tsv:1: the header has no column commit, sha256" in err
    assert not (tmp_path / "out").exists()


def test_a_wrong_file_in_the_folder_is_replaced_by_the_labelled_bytes(tmp_path, snapshot, capsys):
    mirror, commit = snapshot
    (tmp_path / "out" / "images").mkdir(parents=True)
    (tmp_path / "out" / "images" / "a.jpg").write_bytes(b"stale")
    rc, out, _ = _run(capsys, _label_file(tmp_path, _row(commit=commit)), tmp_path / "out", mirror)
    assert rc == 0 and "(1 written, 0 already there)" in out
    assert (tmp_path / "out" / "images" / "a.jpg").read_bytes() == PHOTO


def test_the_script_exits_2_with_one_line_and_no_traceback(tmp_path):
    labels = _label_file(tmp_path, _row(commit="b" * 40))
    run = subprocess.run([sys.executable, str(SCRIPT), str(labels), str(tmp_path / "out"), "--mirror",
                          str(tmp_path / "nothing")], check=False, capture_output=True, text=True, timeout=60)
    assert run.returncode == 2 and run.stdout == ""
    assert run.stderr.startswith("realdata_rebuild: error: ") and run.stderr.count("\n") == 1, run.stderr
    assert "Traceback" not in run.stderr and "fetch tool: github:someone/photos" in run.stderr


def test_a_row_with_the_bytes_of_another_sets_image_is_refused(tmp_path, snapshot):
    """An image belongs to one set: a row whose sha256 another label file names, or a file of the development
    folder has, is refused with both named, and nothing is written."""
    mirror, commit = snapshot
    labels = _label_file(tmp_path, _row(file="images/good.jpg", commit=commit), _row(commit=commit))
    other = tmp_path / "other" / "set_b.tsv"
    other.parent.mkdir()
    other.write_text(HEADER + "\n" + _row(file="images/b.jpg", commit=commit) + "\n", encoding="utf-8")
    script = _script()
    with pytest.raises(script.RebuildError) as err:
        script.rebuild(labels, tmp_path / "out", mirror, others=[other], folders=[])
    assert str(err.value).startswith(f"{labels}:3: images/good.jpg has the bytes of images/b.jpg of set_b.tsv (line 2)")
    assert "an image belongs to one set only" in str(err.value)
    dev = tmp_path / "dev_images"
    dev.mkdir()
    (dev / "x.jpg").write_bytes(PHOTO)
    with pytest.raises(script.RebuildError, match=r"has the bytes of .*dev_images/x\.jpg"):
        script.rebuild(labels, tmp_path / "out", mirror, others=[], folders=[dev])
    assert not (tmp_path / "out").exists()
    done = script.rebuild(labels, tmp_path / "out", mirror, others=[labels, tmp_path / "absent.tsv"], folders=[])
    assert done.written == 2                                # its own rows and a set not made yet are no conflict


@pytest.mark.parametrize("name", ["heldout3", "heldout4"])
def test_the_script_rebuilds_the_newer_heldout_sets_by_default(name):
    assert SETS[name] in {(Path(a), Path(b)) for a, b in _script().KNOWN}

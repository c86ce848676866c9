"""Rebuild a folder of labelled real photographs from its label file and the source repositories.

    python benchmarks/realdata_rebuild.py [LABELS FOLDER] [--mirror DIR]

A label file (``benchmarks/realdata_extra.tsv``, ``benchmarks/realdata_heldout.tsv``,
``benchmarks/realdata_heldout2.tsv``, ``benchmarks/realdata_heldout3.tsv``,
``benchmarks/realdata_heldout4.tsv``: the columns of
``../shared/realdata/MANIFEST.tsv`` plus ``commit`` and ``sha256``; lines starting with ``#`` are
comments) names for each photograph where it came from. For each row this takes the bytes of
``<commit>:<path_in_repo>`` out of the snapshot of ``source_repo`` (the ``fetch`` tool brings
github:<owner>/<name> to ``<mirror>/<owner>+<name>/repo``, a bare git directory), checks their
sha256 against the row's and writes them to ``FOLDER/<file>``. No image is edited or re-encoded.

Every row is read and checked before anything is written: a missing snapshot, a commit or path
the snapshot lacks, a sha256 that differs or a malformed row is one error line naming the label
file's line (exit 2), and the folder stays as it was. A file already there with the right bytes
is left alone.

An image belongs to one set only: a row whose sha256 is that of a row of another project label
file (``KNOWN``) or of a file of the development folder ``../shared/realdata/images`` is refused the
same way, naming both.

With no LABELS FOLDER it rebuilds the five project sets:
``benchmarks/realdata_extra.tsv`` into ``../shared/realdata_extra``,
``benchmarks/realdata_heldout.tsv`` into ``../shared/realdata_heldout``,
``benchmarks/realdata_heldout2.tsv`` into ``../shared/realdata_heldout2``,
``benchmarks/realdata_heldout3.tsv`` into ``../shared/realdata_heldout3`` and
``benchmarks/realdata_heldout4.tsv`` into ``../shared/realdata_heldout4`` (the held-out sets:
build them, never tune on them).
"""
from __future__ import annotations

import argparse
import hashlib
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from reasoner.errors import MirrorError
from reasoner.fileio import atomic_write, read_text

SHARED = HERE.parent.parent / "shared"
#: (label file, folder) pairs rebuilt when no LABELS FOLDER is given
KNOWN = ((HERE / "realdata_extra.tsv", SHARED / "realdata_extra"),
         (HERE / "realdata_heldout.tsv", SHARED / "realdata_heldout"),
         (HERE / "realdata_heldout2.tsv", SHARED / "realdata_heldout2"),
         (HERE / "realdata_heldout3.tsv", SHARED / "realdata_heldout3"),
         (HERE / "realdata_heldout4.tsv", SHARED / "realdata_heldout4"))
#: the development photographs (``../shared/realdata/MANIFEST.tsv`` has no sha256 column: their bytes are hashed)
DEVELOPMENT_IMAGES = SHARED / "realdata" / "images"
DEFAULT_MIRROR = Path("/work/.mirror")
REQUIRED = ("file", "source_repo", "path_in_repo", "commit", "sha256")
MAX_BLOB = 64 * 1024 * 1024          # a snapshot holds no file of 4 MiB or more; refuse what no photo is
_REPO = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*/[A-Za-z0-9][A-Za-z0-9_.-]*$")
_HEX40 = re.compile(r"^[0-9a-f]{40}$")
_HEX64 = re.compile(r"^[0-9a-f]{64}$")


class RebuildError(MirrorError):
    """A label file that cannot be rebuilt from the snapshots (bad row, missing snapshot, mismatch)."""


@dataclass(frozen=True)
class Source:
    """One photograph's origin: the label file's row ``line`` says ``file`` is ``commit:path`` of ``repo``."""
    line: int
    file: str
    repo: str
    path: str
    commit: str
    sha256: str


def read_sources(labels: Path) -> tuple[Source, ...]:
    """The rows of a label file (comment lines skipped), each checked for form: a relative
    ``images/…`` file named once, ``owner/name``, a 40-hex commit and a 64-hex sha256."""
    text = read_text(labels)
    numbered = [(n, line) for n, line in enumerate(text.splitlines(), start=1) if not line.startswith("#")]
    if not numbered or not numbered[0][1].strip():
        raise RebuildError("no header row", source=str(labels))
    head_line, head = numbered[0]
    columns = head.split("\t")
    missing = [c for c in REQUIRED if c not in columns]
    if missing:
        raise RebuildError(f"the header has no column {', '.join(missing)} (a rebuildable label file has "
                           f"{', '.join(REQUIRED)})", source=str(labels), line=head_line)
    out: list[Source] = []
    seen: dict[str, int] = {}
    index = {c: columns.index(c) for c in REQUIRED}
    for n, raw in numbered[1:]:
        if not raw.strip():
            continue
        fields = raw.split("\t")
        if len(fields) != len(columns):
            raise RebuildError(f"{len(fields)} fields where the header has {len(columns)}", source=str(labels), line=n)
        src = Source(n, *(fields[index[c]].strip() for c in REQUIRED[:3]),
                     *(fields[index[c]].strip().lower() for c in REQUIRED[3:]))
        _check_row(src, labels)
        if src.file in seen:
            raise RebuildError(f"{src.file} is named twice (first on line {seen[src.file]})", source=str(labels), line=n)
        seen[src.file] = n
        out.append(src)
    if not out:
        raise RebuildError("no rows", source=str(labels))
    return tuple(out)


def _check_row(src: Source, labels: Path) -> None:
    where = {"source": str(labels), "line": src.line}
    p = PurePosixPath(src.file)
    if p.is_absolute() or ".." in p.parts or "\\" in src.file or len(p.parts) < 2 or p.parts[0] != "images":
        raise RebuildError(f"file {src.file!r} is not a relative path under images/", **where)
    if not _REPO.match(src.repo):
        raise RebuildError(f"source_repo {src.repo!r} is not owner/name", **where)
    if not src.path or src.path.startswith(("/", "-")) or ":" in src.path:
        raise RebuildError(f"path_in_repo {src.path!r} is not a path inside the repository", **where)
    if not _HEX40.match(src.commit):
        raise RebuildError(f"commit {src.commit!r} of {src.file} is not 40 hexadecimal digits", **where)
    if not _HEX64.match(src.sha256):
        raise RebuildError(f"sha256 {src.sha256!r} of {src.file} is not 64 hexadecimal digits", **where)


def snapshot(mirror: Path, repo: str) -> Path:
    """The git directory of ``repo``'s snapshot under ``mirror`` (``<owner>+<name>/repo``, bare, or
    holding a ``.git``), or ``RebuildError`` saying to fetch it."""
    base = mirror / repo.replace("/", "+") / "repo"
    for git_dir in (base, base / ".git"):
        if (git_dir / "HEAD").is_file() and (git_dir / "objects").is_dir():
            return git_dir
    raise RebuildError(f"no snapshot of {repo} at {base} (bring it with the fetch tool: github:{repo})")


def _git(git_dir: Path, *args: str) -> subprocess.CompletedProcess:
    try:
        return subprocess.run(["git", f"--git-dir={git_dir}", *args], check=False, capture_output=True,
                              timeout=120)
    except FileNotFoundError:
        raise RebuildError("git is not installed") from None
    except subprocess.TimeoutExpired:
        raise RebuildError(f"git {args[0]} in {git_dir} took over 120 s") from None


def blob(git_dir: Path, src: Source, labels: Path) -> bytes:
    """The bytes of ``src.commit:src.path`` in the snapshot, checked against ``src.sha256``."""
    where = {"source": str(labels), "line": src.line}
    spec = f"{src.commit}:{src.path}"
    size = _git(git_dir, "cat-file", "-s", spec)
    if size.returncode != 0:
        has_commit = _git(git_dir, "cat-file", "-e", f"{src.commit}^{{commit}}").returncode == 0
        what = (f"{src.path} is not in commit {src.commit[:12]}" if has_commit
                else f"commit {src.commit[:12]} is not in the snapshot")
        raise RebuildError(f"{what} of {src.repo} ({git_dir}; {src.file})", **where)
    if int(size.stdout.strip() or 0) > MAX_BLOB:
        raise RebuildError(f"{spec} of {src.repo} is over {MAX_BLOB >> 20} MiB: not a photograph of this set", **where)
    shown = _git(git_dir, "show", spec)
    if shown.returncode != 0:
        message = shown.stderr.decode("utf-8", "replace").strip().splitlines()
        raise RebuildError(f"git show {spec} in {git_dir} failed: {message[0] if message else shown.returncode}", **where)
    digest = hashlib.sha256(shown.stdout).hexdigest()
    if digest != src.sha256:
        raise RebuildError(f"{src.file}: {src.repo} {spec} has sha256 {digest}, the label file says {src.sha256} "
                           "(a different file: nothing written)", **where)
    return shown.stdout


def taken_digests(labels: Path, others=None, folders=None) -> dict[str, str]:
    """sha256 -> where that image already is, over the label files ``others`` (default: the project's
    ``KNOWN`` label files) other than ``labels`` itself and the files of ``folders`` (default: the development
    images, when that folder exists). A label file of ``others`` that does not exist is skipped (a set not
    made yet); one that is malformed is a ``RebuildError`` naming it."""
    others = [k for k, _ in KNOWN] if others is None else list(others)
    folders = [DEVELOPMENT_IMAGES] if folders is None else list(folders)
    own = Path(labels).resolve()
    taken: dict[str, str] = {}
    for other in others:
        other = Path(other)
        if not other.is_file() or other.resolve() == own:
            continue
        for src in read_sources(other):
            taken.setdefault(src.sha256, f"{src.file} of {other.name} (line {src.line})")
    for folder in folders:
        folder = Path(folder)
        if not folder.is_dir():
            continue
        for f in sorted(folder.iterdir()):
            if f.is_file():
                try:
                    data = f.read_bytes()
                except OSError as exc:
                    raise RebuildError(f"cannot read {f} to compare its bytes: {exc.strerror or exc}") from exc
                taken.setdefault(hashlib.sha256(data).hexdigest(), str(f))
    return taken


def _check_fresh(sources: tuple[Source, ...], labels: Path, taken: dict[str, str]) -> None:
    for src in sources:
        if src.sha256 in taken:
            raise RebuildError(f"{src.file} has the bytes of {taken[src.sha256]}: an image belongs to one set only "
                               "(nothing written)", source=str(labels), line=src.line)


@dataclass(frozen=True)
class Rebuilt:
    folder: Path
    files: int
    written: int
    repositories: int


def rebuild(labels: Path, folder: Path, mirror: Path = DEFAULT_MIRROR, others=None, folders=None) -> Rebuilt:
    """Check every row of ``labels`` against the snapshots and against the images of the other sets
    (``taken_digests(labels, others, folders)``), then write the files into ``folder`` (only those missing
    or different). Nothing is written when any row fails."""
    labels, folder = Path(labels), Path(folder)
    sources = read_sources(labels)
    _check_fresh(sources, labels, taken_digests(labels, others, folders))
    git_dirs: dict[str, Path] = {}
    for src in sources:
        if src.repo not in git_dirs:
            try:
                git_dirs[src.repo] = snapshot(Path(mirror), src.repo)
            except RebuildError as exc:
                raise RebuildError(exc.message, source=str(labels), line=src.line) from None
    data = [(src, blob(git_dirs[src.repo], src, labels)) for src in sources]     # all checked before any write
    written = 0
    for src, payload in data:
        target = folder / src.file
        if target.is_file() and hashlib.sha256(target.read_bytes()).hexdigest() == src.sha256:
            continue
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise RebuildError(f"cannot make {target.parent}: {exc.strerror or exc}") from exc
        atomic_write(target, payload)
        written += 1
    return Rebuilt(folder, len(sources), written, len(git_dirs))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="realdata_rebuild", description=__doc__.split("\n\n")[0])
    ap.add_argument("labels", nargs="?", type=Path, help="label file (.tsv with commit and sha256 columns)")
    ap.add_argument("folder", nargs="?", type=Path, help="folder to write <file> of each row into")
    ap.add_argument("--mirror", type=Path, default=DEFAULT_MIRROR,
                    help=f"where the snapshots are (<owner>+<name>/repo; default {DEFAULT_MIRROR})")
    args = ap.parse_args(argv)
    if (args.labels is None) != (args.folder is None):
        ap.error("give both LABELS and FOLDER, or neither (all the project sets)")
    pairs = KNOWN if args.labels is None else ((args.labels, args.folder),)
    try:
        done = [rebuild(labels, folder, args.mirror) for labels, folder in pairs]
    except MirrorError as exc:
        print(f"realdata_rebuild: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
    for r in done:
        print(f"{r.folder}: {r.files} files from {r.repositories} repositories "
              f"({r.written} written, {r.files - r.written} already there)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""reasoner.fileio (issue 21 §2, §3): bounded reads of regular files only; atomic writes that keep
the target's mode, write through symbolic links and refuse to replace non-regular files."""
from __future__ import annotations

import io
import os
import stat

import pytest

from reasoner.errors import MirrorError, ResourceLimitError
from reasoner.fileio import (
    MAX_TEXT_BYTES,
    atomic_write,
    check_writable,
    max_text_bytes,
    read_stdin,
    read_text,
)


def test_default_bound_is_documented():
    from pathlib import Path
    doc = (Path(__file__).resolve().parents[2] / "docs" / "limits.md").read_text(encoding="utf-8")
    assert MAX_TEXT_BYTES == 64 * 1024 * 1024 and "64 MiB" in doc and "MIRROR_MAX_TEXT_BYTES" in doc


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom", "/dev/null"])
def test_devices_are_refused_without_reading(device):
    if not os.path.exists(device):
        pytest.skip(f"no {device}")
    with pytest.raises(MirrorError, match="character device, expected a regular file"):
        read_text(device)


def test_fifo_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)   # no writer: a blocking open would hang forever
    with pytest.raises(MirrorError, match=r"FIFO \(named pipe\), expected a regular file"):
        read_text(fifo)


def test_directory_and_missing(tmp_path):
    with pytest.raises(MirrorError, match="is a directory"):
        read_text(tmp_path)
    with pytest.raises(MirrorError, match="no such file"):
        read_text(tmp_path / "missing")


def test_size_bound(tmp_path, monkeypatch):
    monkeypatch.setenv("MIRROR_MAX_TEXT_BYTES", "10")
    assert max_text_bytes() == 10
    ok, big = tmp_path / "ok.txt", tmp_path / "big.txt"
    ok.write_text("x" * 10)
    big.write_text("x" * 11)
    assert read_text(ok) == "x" * 10
    with pytest.raises(ResourceLimitError, match=r"big.txt: 11 bytes, more than the limit of 10 bytes"):
        read_text(big)


@pytest.mark.parametrize("value", ["lots", "0", "-5"])
def test_bad_bound_setting(monkeypatch, value):
    monkeypatch.setenv("MIRROR_MAX_TEXT_BYTES", value)
    with pytest.raises(MirrorError, match="MIRROR_MAX_TEXT_BYTES must be"):
        max_text_bytes()


def test_stdin_bound(monkeypatch):
    monkeypatch.setenv("MIRROR_MAX_TEXT_BYTES", "4")

    assert read_stdin(io.TextIOWrapper(io.BytesIO(b"abcd"), encoding="utf-8")) == "abcd"
    with pytest.raises(ResourceLimitError, match="<stdin>: more than the limit of 4 bytes"):
        read_stdin(io.TextIOWrapper(io.BytesIO(b"abcde"), encoding="utf-8"))
    with pytest.raises(ResourceLimitError):
        read_stdin(io.StringIO("abcde"))
    with pytest.raises(MirrorError, match="binary file"):
        read_stdin(io.TextIOWrapper(io.BytesIO(b"a\0"), encoding="utf-8"))


def test_atomic_write_keeps_mode(tmp_path):
    path = tmp_path / "lexicon.ccg"
    path.write_text("old\n")
    os.chmod(path, 0o664)
    atomic_write(path, "new\n")
    assert path.read_text() == "new\n"
    assert stat.S_IMODE(path.stat().st_mode) == 0o664
    os.chmod(path, 0o640)
    atomic_write(path, "newer\n")
    assert stat.S_IMODE(path.stat().st_mode) == 0o640


def test_atomic_write_new_file_gets_umask(tmp_path):
    old = os.umask(0o027)
    try:
        atomic_write(tmp_path / "a", "x")
        os.umask(0o002)
        atomic_write(tmp_path / "b", "x")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "a").stat().st_mode) == 0o640
    assert stat.S_IMODE((tmp_path / "b").stat().st_mode) == 0o664


def test_atomic_write_through_symlink(tmp_path):
    real = tmp_path / "real.ccg"
    real.write_text("old\n")
    os.chmod(real, 0o644)
    link = tmp_path / "link.ccg"
    link.symlink_to("real.ccg")
    atomic_write(link, "new\n")
    assert link.is_symlink() and os.readlink(link) == "real.ccg"
    assert real.read_text() == "new\n" and stat.S_IMODE(real.stat().st_mode) == 0o644
    dangling = tmp_path / "dangling"
    dangling.symlink_to("created.txt")
    atomic_write(dangling, "made\n")
    assert dangling.is_symlink() and (tmp_path / "created.txt").read_text() == "made\n"


def test_atomic_write_refuses_non_regular(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with pytest.raises(MirrorError, match="FIFO .*refusing to replace it, nothing was changed"):
        atomic_write(fifo, "x")
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    (tmp_path / "folder").mkdir()
    with pytest.raises(MirrorError, match="is a directory; nothing was changed"):
        atomic_write(tmp_path / "folder", "x")
    link = tmp_path / "to-pipe"
    link.symlink_to(fifo)
    with pytest.raises(MirrorError, match="FIFO"):
        atomic_write(link, "x")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["folder", "pipe", "to-pipe"]  # no temporary left
    if os.path.exists("/dev/null"):
        with pytest.raises(MirrorError, match="character device"):
            atomic_write("/dev/null", "x")
        assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_check_writable(tmp_path):
    assert check_writable(tmp_path / "out.ccg") == tmp_path / "out.ccg"
    assert list(tmp_path.iterdir()) == []          # nothing created
    with pytest.raises(MirrorError, match="no such folder"):
        check_writable(tmp_path / "missing" / "out.ccg")
    (tmp_path / "d").mkdir()
    with pytest.raises(MirrorError, match="is a directory"):
        check_writable(tmp_path / "d")
    if os.geteuid() != 0:
        ro = tmp_path / "ro"
        ro.mkdir()
        os.chmod(ro, 0o555)
        try:
            with pytest.raises(MirrorError, match="Permission denied"):
                check_writable(ro / "out.ccg")
        finally:
            os.chmod(ro, 0o755)


def test_repl_save_keeps_devices_and_modes(tmp_path, capsys):
    """The issue's cases through the REPL: ``save /dev/full`` (as root it replaced the device
    node) and a 0664 lexicon that became 0600."""
    from reasoner.cli import main
    lexicon = tmp_path / "lex.ccg"
    lexicon.write_text("type NP : e\ncut := (AP\\NP)/NP : \\y.\\x.cut(x,y) @ 0.5\n", encoding="utf-8")
    os.chmod(lexicon, 0o664)
    script = tmp_path / "save.txt"
    script.write_text(f"save {lexicon}\n", encoding="utf-8")
    assert main(["repl", "--lexicon", str(lexicon), "--script", str(script)]) == 0
    assert stat.S_IMODE(lexicon.stat().st_mode) == 0o664
    if os.path.exists("/dev/full"):
        before = os.stat("/dev/full")
        script.write_text("save /dev/full\n", encoding="utf-8")
        assert main(["repl", "--lexicon", str(lexicon), "--script", str(script)]) == 2
        assert "the suffix says the format" in capsys.readouterr().err   # refused before writing
        link = tmp_path / "full.ccg"             # a lexicon name that leads to the device
        link.symlink_to("/dev/full")
        script.write_text(f"save {link}\n", encoding="utf-8")
        assert main(["repl", "--lexicon", str(lexicon), "--script", str(script)]) == 2
        assert "character device, not a regular file" in capsys.readouterr().err
        assert link.is_symlink()
        after = os.stat("/dev/full")
        assert stat.S_ISCHR(after.st_mode) and after.st_rdev == before.st_rdev

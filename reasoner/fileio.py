"""Reading and writing files safely.

``read_text`` reads a regular UTF-8 text file of bounded size (``MAX_TEXT_BYTES``, see
docs/limits.md); ``read_stdin`` reads standard input under the same bound. ``atomic_write``
writes a temporary file beside the target and renames it over the target, so a crash or a full
disk mid-write leaves the previous file intact; it keeps the target's permissions, writes
through a symbolic link to the file it names, and refuses to replace what is not a regular file.
``check_writable`` asks, before long work, whether ``atomic_write`` could write a path.
"""
from __future__ import annotations

import os
import stat
import sys
import tempfile
from pathlib import Path

from .errors import MirrorError, ResourceLimitError

__all__ = ["MAX_TEXT_BYTES", "max_text_bytes", "read_text", "read_bytes", "read_stdin", "is_terminal", "regular_file",
           "atomic_write", "check_writable"]

#: Largest text file read (bytes; 64 MiB). ``MIRROR_MAX_TEXT_BYTES`` in the environment overrides it.
MAX_TEXT_BYTES = 64 * 1024 * 1024
_LIMIT_ENV = "MIRROR_MAX_TEXT_BYTES"


def max_text_bytes() -> int:
    """The text-file size bound in force: ``$MIRROR_MAX_TEXT_BYTES`` or ``MAX_TEXT_BYTES``."""
    raw = os.environ.get(_LIMIT_ENV)
    if raw is None or not raw.strip():
        return MAX_TEXT_BYTES
    try:
        value = int(raw)
    except ValueError:
        raise MirrorError(f"{_LIMIT_ENV} must be a whole number of bytes, got {raw!r}") from None
    if value < 1:
        raise MirrorError(f"{_LIMIT_ENV} must be at least 1, got {value}")
    return value


def _size(n: int) -> str:
    for unit, scale in (("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if n >= scale:
            return f"{n / scale:.1f} {unit}"
    return f"{n} bytes"


def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket"), (stat.S_ISLNK, "a symbolic link")):
        if test(mode):
            return name
    return "not a regular file"


def _too_big(path, size: int | None, limit: int) -> ResourceLimitError:
    what = f"{_size(size)}, " if size is not None else ""
    return ResourceLimitError(f"{path}: {what}more than the limit of {_size(limit)} for a text file "
                              f"(docs/limits.md; {_LIMIT_ENV} changes it)")


def regular_file(path: str | os.PathLike) -> os.stat_result:
    """``path``'s status when it is a regular file (after symbolic links); otherwise a ``MirrorError``
    saying what it is (missing, a directory, a FIFO, a device, …). Never opens the file."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise MirrorError(f"{path}: no such file") from None
    except OSError as exc:
        raise MirrorError(f"{path}: cannot read: {exc.strerror or exc}") from None
    if stat.S_ISDIR(st.st_mode):
        raise MirrorError(f"{path}: is a directory, expected a file")
    if not stat.S_ISREG(st.st_mode):
        raise MirrorError(f"{path}: is {_kind(st.st_mode)}, expected a regular file")
    return st


def _read_bounded(handle, limit: int, path) -> bytes:
    """At most ``limit`` bytes from a binary stream; a ``ResourceLimitError`` when it holds more."""
    raw = handle.read(limit + 1)
    if len(raw) > limit:
        raise _too_big(path, None, limit)
    return raw


def read_bytes(path: str | os.PathLike, limit: int | None = None) -> bytes:
    """The bytes of the regular file ``path``, at most ``limit`` (default :func:`max_text_bytes`).

    FIFOs, sockets and devices are refused without being opened for long (a FIFO is opened
    non-blocking, so a missing writer does not hang the read); a file over the bound is refused
    before it is read, and one that grows past it while read is refused too."""
    path = Path(path)
    limit = max_text_bytes() if limit is None else limit
    regular_file(path)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise MirrorError(f"{path}: no such file") from None
    except OSError as exc:
        raise MirrorError(f"{path}: cannot read: {exc.strerror or exc}") from None
    with os.fdopen(fd, "rb") as handle:
        st = os.fstat(handle.fileno())   # the file opened, not the name checked (it may have changed)
        if not stat.S_ISREG(st.st_mode):
            raise MirrorError(f"{path}: is {_kind(st.st_mode)}, expected a regular file")
        if st.st_size > limit:
            raise _too_big(path, st.st_size, limit)
        try:
            return _read_bounded(handle, limit, path)
        except OSError as exc:
            raise MirrorError(f"{path}: cannot read: {exc.strerror or exc}") from None


def _decode(raw: bytes, source: str) -> str:
    """UTF-8 text; a leading byte-order mark (``EF BB BF``, as some editors write) is dropped."""
    if raw.startswith(b"\xef\xbb\xbf"):
        raw = raw[3:]
    if b"\x00" in raw:
        raise MirrorError(f"{source}: binary file (NUL bytes), expected UTF-8 text")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise MirrorError(f"not valid UTF-8 text (byte {exc.start})", source=source, line=line) from None


def read_text(path: str | os.PathLike) -> str:
    """Read a UTF-8 text file, turning I/O and decoding failures into a ``MirrorError``.

    Only regular files of at most :func:`max_text_bytes` bytes are read (``ResourceLimitError``
    beyond); FIFOs and devices (``/dev/zero``) are refused. Standard input: :func:`read_stdin`."""
    path = Path(path)
    return _decode(read_bytes(path), str(path))


def is_terminal(stream) -> bool:
    """Is ``stream`` a terminal (progress lines go there; a pipe or file gets results only)?"""
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


def read_stdin(stream=None, source: str = "<stdin>") -> str:
    """All of standard input (or ``stream``) as UTF-8 text, under the same bound as ``read_text``."""
    stream = sys.stdin if stream is None else stream
    limit = max_text_bytes()
    binary = getattr(stream, "buffer", None)
    if binary is not None:
        try:
            return _decode(_read_bounded(binary, limit, source), source)
        except OSError as exc:
            raise MirrorError(f"{source}: cannot read: {exc.strerror or exc}") from None
    text = stream.read(limit + 1)   # a text stream (tests, StringIO): bounded in characters
    if len(text) > limit:
        raise _too_big(source, None, limit)
    return text.removeprefix("\ufeff")


def _umask() -> int:
    """The process's umask, read without changing it where Linux shows it (``/proc/self/status``)."""
    try:
        with open("/proc/self/status", encoding="ascii") as handle:
            for line in handle:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)   # elsewhere: set and restore (not thread-safe, but brief)
    os.umask(mask)
    return mask


def _target(path: Path) -> tuple[Path, os.stat_result | None]:
    """The file a write to ``path`` should replace (symbolic links followed) and its status
    (None when it does not exist yet); a ``MirrorError`` when it is not a regular file."""
    target = Path(os.path.realpath(path)) if path.is_symlink() else path
    try:
        st = os.stat(target)
    except FileNotFoundError:
        return target, None
    except OSError as exc:
        raise MirrorError(f"cannot write {path}: {exc.strerror or exc}") from None
    if stat.S_ISDIR(st.st_mode):
        raise MirrorError(f"cannot write {path}: is a directory; nothing was changed")
    if not stat.S_ISREG(st.st_mode):
        raise MirrorError(f"cannot write {path}: is {_kind(st.st_mode)}, not a regular file; "
                          f"refusing to replace it, nothing was changed")
    return target, st


def check_writable(path: str | os.PathLike) -> Path:
    """Raise a ``MirrorError`` now if :func:`atomic_write` could not write ``path`` (missing or
    read-only folder, a directory or device in the way); create nothing. For a command that
    works long before it writes. Returns the path written to (symbolic links followed)."""
    path = Path(path)
    target, _ = _target(path)
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise MirrorError(f"cannot write {path}: no such folder {folder}")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".check", dir=folder)
    except OSError as exc:
        raise MirrorError(f"cannot write {path}: {exc.strerror or exc}") from None
    os.close(fd)
    os.unlink(tmp)
    return target


def atomic_write(path: str | os.PathLike, data: str | bytes, encoding: str = "utf-8") -> Path:
    """Write ``data`` to ``path`` via a temporary file in the same folder, fsync, then rename.

    An existing file keeps its permission bits (and owner, where allowed); a new file gets
    ``0666`` less the umask. A symbolic link is written through (the file it names is replaced,
    the link stays). Anything but a regular file at ``path`` (directory, device, FIFO, socket) is
    refused with a ``MirrorError`` and left untouched. Returns ``path``."""
    path = Path(path)
    payload = data.encode(encoding) if isinstance(data, str) else data
    target, st = _target(path)
    folder = target.parent if str(target.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise MirrorError(f"cannot write {path}: {exc.strerror or exc}") from exc
    try:
        with os.fdopen(fd, "wb") as handle:
            if st is not None:
                os.fchmod(handle.fileno(), stat.S_IMODE(st.st_mode))
                if (st.st_uid, st.st_gid) != (os.geteuid(), os.getegid()):
                    try:
                        os.fchown(handle.fileno(), st.st_uid, st.st_gid)
                    except OSError:
                        pass   # not ours to give away: the new file keeps our ownership
            else:
                os.fchmod(handle.fileno(), 0o666 & ~_umask())
            handle.write(payload)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, target)
    except OSError as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise MirrorError(f"cannot write {path}: {exc.strerror or exc}; the previous file is intact") from exc
    return path

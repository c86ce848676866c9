"""Reading and writing files safely.

``read_text`` reads a regular UTF-8 text file of bounded size (``MAX_TEXT_BYTES``, see
docs/limits.md); ``read_stdin`` reads standard input under the same bound. ``atomic_write``
writes a temporary file beside the target and renames it over the target, so a crash or a full
disk mid-write leaves the previous file intact; it keeps the target's permissions, writes
through a symbolic link to the file it names, and refuses to replace what is not a regular file.
``check_writable`` asks, before long work, whether ``atomic_write`` could write a path.

``text_blocks``/``stdin_blocks`` (and ``iter_lines``/``stdin_lines`` over them) stream the same
text a block of lines at a time, with the same checks and messages (and a bound on one line), so
a long input is never held whole: memory is one block, whatever the size of the file.
"""
from __future__ import annotations

import os
import stat
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

from .errors import MirrorError, ResourceLimitError

__all__ = [
    "MAX_LINE_BYTES",
    "MAX_TEXT_BYTES",
    "TextBlocks",
    "atomic_write",
    "check_writable",
    "is_terminal",
    "iter_lines",
    "max_text_bytes",
    "read_bytes",
    "read_stdin",
    "read_text",
    "regular_file",
    "stdin_blocks",
    "stdin_lines",
    "text_blocks",
]

#: Largest text file read (bytes; 64 MiB). ``MIRROR_MAX_TEXT_BYTES`` in the environment overrides it.
MAX_TEXT_BYTES = 64 * 1024 * 1024
_LIMIT_ENV = "MIRROR_MAX_TEXT_BYTES"
#: Longest line a streamed text input may hold (bytes, its line break included; 64 MiB, or the text
#: bound when that is lower). A stream holds a block of lines at a time, so raising
#: ``MIRROR_MAX_TEXT_BYTES`` to stream a larger file costs no memory; this bound keeps one line from
#: costing it.
MAX_LINE_BYTES = 64 * 1024 * 1024
_BLOCK = 1 << 20   # bytes read at a time by the streaming readers (unless told)
_BOM = b"\xef\xbb\xbf"   # UTF-8's byte-order mark, dropped where a text starts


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


def _open_regular(path: Path, limit: int):
    """A binary handle on the regular file ``path`` of at most ``limit`` bytes (see ``read_bytes``)."""
    regular_file(path)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise MirrorError(f"{path}: no such file") from None
    except OSError as exc:
        raise MirrorError(f"{path}: cannot read: {exc.strerror or exc}") from None
    handle = os.fdopen(fd, "rb")
    try:
        st = os.fstat(handle.fileno())   # the file opened, not the name checked (it may have changed)
        if not stat.S_ISREG(st.st_mode):
            raise MirrorError(f"{path}: is {_kind(st.st_mode)}, expected a regular file")
        if st.st_size > limit:
            raise _too_big(path, st.st_size, limit)
    except BaseException:
        handle.close()
        raise
    return handle


def read_bytes(path: str | os.PathLike, limit: int | None = None) -> bytes:
    """The bytes of the regular file ``path``, at most ``limit`` (default :func:`max_text_bytes`).

    FIFOs, sockets and devices are refused without being opened for long (a FIFO is opened
    non-blocking, so a missing writer does not hang the read); a file over the bound is refused
    before it is read, and one that grows past it while read is refused too."""
    path = Path(path)
    limit = max_text_bytes() if limit is None else limit
    with _open_regular(path, limit) as handle:
        try:
            return _read_bounded(handle, limit, path)
        except OSError as exc:
            raise MirrorError(f"{path}: cannot read: {exc.strerror or exc}") from None


def _decode(raw: bytes, source: str) -> str:
    """UTF-8 text; a leading byte-order mark (``EF BB BF``, as some editors write) is dropped."""
    raw = raw.removeprefix(_BOM)
    if b"\x00" in raw:
        raise _binary(source)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise _not_utf8(raw, exc.start, source) from None


def _not_utf8(raw: bytes, at: int, source: str, offset: int = 0, lines: int = 0) -> MirrorError:
    """The error for the bad byte ``raw[at]``: its line and column (in characters) and its byte
    offset in the text. ``raw`` is a block of the text that starts a line, ``offset`` bytes and
    ``lines`` line breaks into it."""
    start = raw.rfind(b"\n", 0, at) + 1
    column = len(raw[start:at].decode("utf-8")) + 1
    return MirrorError(f"not valid UTF-8 text (byte {offset + at})", source=source,
                       line=lines + raw.count(b"\n", 0, at) + 1, column=column)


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


def text_blocks(path: str | os.PathLike, block: int | None = None) -> TextBlocks:
    """The text :func:`read_text` would return, streamed: blocks of about ``block`` bytes, each
    cut after a ``\\n`` (so every block but the last ends a line, a ``\\r\\n`` stays whole and the
    blocks' ``splitlines()`` are the text's). The file is checked and opened now (missing, a
    directory, a FIFO or device, over the size bound: ``read_text``'s errors, raised here); each
    block is checked as it is read (NUL bytes, invalid UTF-8 with its line, column and byte, a
    line over :data:`MAX_LINE_BYTES`, a file that grew past the bound). Used as a context
    manager (see :class:`TextBlocks`), an error of the work done on the blocks is reported as
    ``read_text`` would have reported it."""
    path = Path(path)
    limit = max_text_bytes()
    return TextBlocks(_open_regular(path, limit), str(path), limit, block, close=True)


def stdin_blocks(stream=None, source: str = "<stdin>", block: int | None = None) -> TextBlocks:
    """Standard input (or ``stream``) as :func:`text_blocks` streams a file, under the bound of
    :func:`read_stdin` and with its messages (a text stream, as in tests: bounded in characters)."""
    stream = sys.stdin if stream is None else stream
    binary = getattr(stream, "buffer", None)
    blocks = TextBlocks(stream if binary is None else binary, source, max_text_bytes(), block, close=False,
                        text=binary is None)
    blocks.stream = stream   # kept alive (a text wrapper closes its buffer when it goes)
    return blocks


def iter_lines(path: str | os.PathLike, block: int | None = None) -> Iterator[str]:
    """``read_text(path).splitlines()`` one line at a time (:func:`text_blocks`' checks)."""
    with text_blocks(path, block) as blocks:
        for part in blocks:
            yield from part.splitlines()


def stdin_lines(stream=None, source: str = "<stdin>", block: int | None = None) -> Iterator[str]:
    """``read_stdin().splitlines()`` one line at a time (:func:`stdin_blocks`' checks)."""
    with stdin_blocks(stream, source, block) as blocks:
        for part in blocks:
            yield from part.splitlines()


class TextBlocks:
    """An iterator of checked, decoded blocks of whole lines of a binary stream (or a text one).

    Reading stops at the first error, so a stream is checked as far as it was read. As a context
    manager it reports what ``read_text``/``read_stdin``, reading everything first, would have
    reported: when the block of work ends with a ``MirrorError`` (a bad record, the reader's own
    error), the rest of the input is read through, one block at a time, and an error of the input
    as a whole takes its place: over the size bound first, then NUL bytes anywhere, then the
    first invalid UTF-8 byte if it comes before the error's block. The handle is closed on exit
    (a file's; standard input is left open)."""

    def __init__(self, handle, source: str, limit: int, block: int | None, close: bool, text: bool = False):
        self.source, self.stream = source, handle
        self._handle, self._limit, self._close, self._text = handle, limit, close, text
        self._line_limit = min(limit, MAX_LINE_BYTES)
        block = _BLOCK if block is None else block
        self._size = max(1, min(block, self._line_limit))   # a line inside one read never passes the line bound
        self._total = self._offset = self._lines = 0        # bytes read; bytes and line breaks before the carry
        self._carry = "" if text else b""
        self._first, self._done, self._drained = True, False, False
        self._kind: str | None = None                       # the reader's own error: bound, binary, utf8, line

    def __iter__(self):
        return self

    def __enter__(self):
        return self

    def __exit__(self, kind, error, tb):
        try:
            if isinstance(error, MirrorError):
                first = self.first_error(error)
                if first is not error:
                    raise first from None
        finally:
            self.close()
        return False

    def close(self) -> None:
        self._done = True
        if self._close:
            self._handle.close()

    def _read(self):
        if self._close and self._handle.closed:   # a file read to its end (closed there)
            return self._carry[:0]
        try:
            chunk = self._handle.read(self._size)
        except OSError as exc:
            raise MirrorError(f"{self.source}: cannot read: {exc.strerror or exc}") from None
        self._total += len(chunk)
        if self._total > self._limit:
            self._kind, self._done = "bound", True
            raise _too_big(self.source, None, self._limit)
        return chunk

    def __next__(self) -> str:
        if self._done:
            raise StopIteration
        if self._text:
            return self._next_text()
        while True:
            chunk = self._read()
            carry = self._carry
            if not chunk:   # the end: the last line, without a line break
                self._done = True
                if self._close:
                    self._handle.close()
                if not carry:
                    raise StopIteration
                self._carry = b""
                return self._checked(carry)
            if self._first:   # a leading byte-order mark is dropped (as read_text drops it)
                chunk, carry = carry + chunk, b""
                if len(chunk) < 3 and _BOM.startswith(chunk):   # too short to tell yet
                    self._carry = chunk
                    continue
                chunk, self._first = chunk.removeprefix(_BOM), False
                self._carry = b""
            cut = chunk.rfind(b"\n")
            if cut < 0:
                self._carry = carry = carry + chunk
                if len(carry) > self._line_limit:
                    raise self._too_long()
                continue
            if carry:
                if len(carry) + chunk.find(b"\n") + 1 > self._line_limit:
                    raise self._too_long()
                part = carry + chunk[:cut + 1]
            else:
                part = chunk[:cut + 1] if cut + 1 < len(chunk) else chunk
            self._carry = chunk[cut + 1:]
            return self._checked(part)

    def _too_long(self) -> ResourceLimitError:
        self._kind, self._done = "line", True
        return ResourceLimitError(f"a line longer than the limit of {_size(self._line_limit)} for a line of text "
                                  f"(docs/limits.md)", source=self.source, line=self._lines + 1)

    def _checked(self, raw: bytes) -> str:
        """A block of whole lines as text (``_decode``'s checks, the error placed in the whole text)."""
        if b"\x00" in raw:
            self._kind, self._done = "binary", True
            raise _binary(self.source)
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            self._kind, self._done = "utf8", True
            raise _not_utf8(raw, exc.start, self.source, self._offset, self._lines) from None
        self._offset += len(raw)
        self._lines += raw.count(b"\n")
        return text

    def _next_text(self) -> str:
        while True:
            chunk = self._read()
            if not chunk:
                self._done = True
                carry, self._carry = self._carry, ""
                if not carry:
                    raise StopIteration
                return carry
            if self._first:
                chunk, self._first = chunk.removeprefix("\ufeff"), False
            cut = chunk.rfind("\n")
            if cut < 0:
                self._carry += chunk
                continue
            part, self._carry = self._carry + chunk[:cut + 1], chunk[cut + 1:]
            return part

    def first_error(self, error: MirrorError) -> MirrorError:
        """The error to report for reading or work that stopped at ``error``: the rest of the
        input is read (a block at a time, nothing kept) for an error ``read_text`` would have
        found first (see the class). ``error`` when there is none."""
        kind = self._kind
        if kind == "bound" or self._drained:
            return error
        self._drained = True
        nul, utf8 = not self._text and b"\x00" in self._carry, None   # the carry: read, not yet given out
        look_utf8 = kind is None and not self._text   # a later invalid byte comes before a record's error
        # what follows the blocks given out (after a reader's error, its block was read past)
        pending, offset, lines = (b"" if kind else self._carry), self._offset, self._lines
        while True:
            try:
                chunk = self._read()
            except ResourceLimitError as over:
                return over
            except MirrorError:   # unreadable from here: what was found stands
                break
            if self._text:
                if not chunk:
                    break
                continue
            nul = nul or b"\x00" in chunk
            if look_utf8:
                data = pending + chunk
                cut = len(data) - 1 if not chunk else data.rfind(b"\n")
                if cut < 0:
                    pending = data
                    if len(pending) > self._line_limit:   # a line too long to hold: not decoded
                        look_utf8, pending = False, b""
                else:
                    part, pending = data[:cut + 1], data[cut + 1:]
                    try:
                        part.decode("utf-8")
                    except UnicodeDecodeError as exc:
                        utf8, look_utf8 = _not_utf8(part, exc.start, self.source, offset, lines), False
                    offset += len(part)
                    lines += part.count(b"\n")
            if not chunk:
                break
        if nul and kind != "binary":
            return _binary(self.source)
        return utf8 if utf8 is not None else error




def _binary(source: str) -> MirrorError:
    return MirrorError(f"{source}: binary file (NUL bytes), expected UTF-8 text")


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

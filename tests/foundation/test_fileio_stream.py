"""reasoner.fileio's streaming readers (issue 26): ``text_blocks``/``stdin_blocks`` give the text
``read_text``/``read_stdin`` give, a block of whole lines at a time, with the same errors; used as a
context manager they report what reading everything first would have reported (over the bound,
then NUL bytes anywhere, then the first invalid UTF-8 byte, then the work's own error)."""
from __future__ import annotations

import io
import json
import tracemalloc

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from reasoner.errors import MirrorError, ResourceLimitError
from reasoner.fileio import (
    iter_lines,
    read_stdin,
    read_text,
    stdin_blocks,
    stdin_lines,
    text_blocks,
)
from reasoner.streams import (
    iter_triplets_from_blocks,
    iter_triplets_from_text,
    iter_visual_sentences,
    iter_visual_sentences_from_blocks,
)


def _outcome(fn):
    try:
        return ("ok", fn())
    except MirrorError as exc:
        return (type(exc).__name__, str(exc))


def _whole(path, work):
    """The old way: the whole text read first, then the work on it."""
    return _outcome(lambda: work(read_text(path)))


def _streamed(path, work_blocks, block):
    def run():
        with text_blocks(path, block) as blocks:
            return work_blocks(blocks)
    return _outcome(run)


def _assert_streamed_is_whole(path, data: bytes, of_text, of_blocks, block):
    """The values or the error of ``of_blocks`` over ``data`` streamed are ``of_text``'s of it read whole."""
    path.write_bytes(data)
    source = str(path)
    assert _streamed(path, lambda blocks: list(of_blocks(blocks, source)), block) == \
        _whole(path, lambda text: list(of_text(text, source)))


# pieces of a file: good and bad lines, bytes that are not UTF-8, NUL bytes, line breaks of all kinds
PIECES = ["LeftHand Grasp Knife\n", "LeftHand Ungrasp Knife\n", "RightHand Grasp Bowl\r\n", "# note\n", "\n",
          "Lefthand\n", "a b c d\n", "caf\u00e9 Grasp Knife\n", "\u2028", "\r", "x"]
BYTES = [b"\xff", b"\x00", b"\xe9", b"\xef\xbb\xbf", b"\xc3", b"\xe2\x82"]
piece = st.one_of(st.sampled_from(PIECES).map(lambda s: s.encode()), st.sampled_from(BYTES))
content = st.lists(piece, max_size=30).map(b"".join)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(content, st.integers(1, 40))
@example(b"\xef\xbb\xbfLeftHand Grasp Knife\n", 1)
@example(b"LeftHand Grasp Knife\nLefthand\n" + b"x" * 50 + b"\x00\n", 8)   # a NUL after the bad line
@example(b"Lefthand\n" + b"a" * 50 + b"caf\xe9\n", 4)                      # invalid UTF-8 after it
@example(b"caf\xe9\n\x00", 2)                                               # NUL wins over UTF-8
def test_triplet_text_streamed_is_read_whole(tmp_path, data, block):
    _assert_streamed_is_whole(tmp_path / "t.txt", data, iter_triplets_from_text, iter_triplets_from_blocks, block)


def _sentence(i: int) -> str:
    return json.dumps({"left_grasp": {"PoS": 1.0}, "left_object": {"knife": 0.75, "bowl": 0.25},
                       "action": {"Cut": 1.0}, "right_grasp": {"PrS": 1.0}, "right_object": {"tofu": 1.0},
                       "id": f"s{i}"})


RECORDS = [_sentence(0), _sentence(1), '{"left_grasp": 3}', '{"a": [1, }', "[1, 2]", "  " + _sentence(2), "# c", ""]
record_piece = st.one_of(st.sampled_from(RECORDS).map(lambda s: (s + "\n").encode()), st.sampled_from(BYTES))


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(record_piece, max_size=12).map(b"".join), st.integers(1, 200))
@example(b'{"a": [1, }\n', 3)   # a JSON syntax error: its caret under the line, as in the whole text
def test_visual_sentences_streamed_are_read_whole(tmp_path, data, block):
    _assert_streamed_is_whole(tmp_path / "vs.jsonl", data, iter_visual_sentences, iter_visual_sentences_from_blocks,
                              block)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.sampled_from(["subject,action,patient\n", "LeftHand,Grasp,Knife\n", "RightHand,Grasp,Bowl\r\n",
                                 '"LeftHand","Ungrasp",Knife\n', 'a,"b\nc",d\n', "a,b\n", ",,\n", "# x,y\n"]),
                min_size=1, max_size=10).map("".join), st.integers(1, 30))
def test_csv_streamed_is_read_whole(tmp_path, text, block):
    _assert_streamed_is_whole(tmp_path / "t.csv", text.encode(), lambda t, source: iter_triplets_from_text(t, source, "csv"),
                              lambda blocks, source: iter_triplets_from_blocks(blocks, source, "csv"), block)


def test_an_error_of_the_work_gives_way_to_an_error_of_the_input(tmp_path):
    """The work stops at line 1; reading the whole file first would have found the NUL (block 3),
    an invalid byte (then the NUL still wins), or nothing (the work's error stands)."""
    good = b"LeftHand Grasp Knife\n" * 5
    for tail, says in ((b"x\x00\n", "binary file"), (b"caf\xe9\n", "t.txt:6:4: not valid UTF-8 text (byte 108)"),
                       (b"caf\xe9\n\x00", "binary file"), (b"fine\n", "the work's")):
        path = tmp_path / "t.txt"
        path.write_bytes(good + tail)
        with pytest.raises(MirrorError) as info, text_blocks(path, block=16) as blocks:
            next(blocks)
            raise MirrorError("the work's own error")
        assert says in str(info.value)
        if says != "the work's":
            assert _whole(path, lambda text: None)[1] == str(info.value)


def test_utf8_error_names_line_column_and_byte(tmp_path):
    path = tmp_path / "t.txt"
    path.write_bytes(b"\xef\xbb\xbfab\ncd\xc3\xa9f\xff\n")
    with pytest.raises(MirrorError) as whole:
        read_text(path)
    assert str(whole.value) == f"{path}:2:5: not valid UTF-8 text (byte 8)"   # the offset after the BOM, as before
    for block in (1, 2, 5, 100):
        with pytest.raises(MirrorError) as streamed:
            list(text_blocks(path, block))
        assert str(streamed.value) == str(whole.value)


def test_missing_directory_and_device_refused_when_opened(tmp_path):
    with pytest.raises(MirrorError, match="no such file"):
        text_blocks(tmp_path / "missing")
    with pytest.raises(MirrorError, match="is a directory"):
        text_blocks(tmp_path)
    with pytest.raises(MirrorError, match="character device, expected a regular file"):
        text_blocks("/dev/zero")


def test_size_bound_and_line_bound(tmp_path, monkeypatch):
    path = tmp_path / "big.txt"
    path.write_text("x" * 11)
    monkeypatch.setenv("MIRROR_MAX_TEXT_BYTES", "10")
    with pytest.raises(ResourceLimitError, match=r"big.txt: 11 bytes, more than the limit of 10 bytes"):
        text_blocks(path)
    # a raised text bound streams a larger file; one line still may not pass MAX_LINE_BYTES
    monkeypatch.setenv("MIRROR_MAX_TEXT_BYTES", "1000")
    monkeypatch.setattr("reasoner.fileio.MAX_LINE_BYTES", 8)
    path.write_bytes(b"1234567\n" * 3 + b"123456789\nabc\n")
    with pytest.raises(ResourceLimitError) as info:
        list(text_blocks(path, block=3))
    assert str(info.value) == f"{path}:4: a line longer than the limit of 8 bytes for a line of text (docs/limits.md)"
    path.write_bytes(b"1234567\n" * 30)
    assert "".join(text_blocks(path, block=3)) == "1234567\n" * 30


def test_stdin_blocks_are_read_stdin(monkeypatch):
    data = b"\xef\xbb\xbfLeftHand Grasp Knife\r\nRightHand Grasp Bowl\n\nx"
    for block in (1, 3, 7, 1 << 20):
        assert "".join(stdin_blocks(io.TextIOWrapper(io.BytesIO(data), encoding="utf-8"), block=block)) == \
            read_stdin(io.TextIOWrapper(io.BytesIO(data), encoding="utf-8"))
        assert list(stdin_lines(io.StringIO("\ufeffa\nb\r\nc"), block=block)) == ["a", "b", "c"]
    monkeypatch.setenv("MIRROR_MAX_TEXT_BYTES", "4")
    for stream in (io.TextIOWrapper(io.BytesIO(b"abcde"), encoding="utf-8"), io.StringIO("abcde")):
        with pytest.raises(ResourceLimitError, match="<stdin>: more than the limit of 4 bytes"):
            list(stdin_blocks(stream))
    with pytest.raises(MirrorError, match="binary file"):
        list(stdin_blocks(io.TextIOWrapper(io.BytesIO(b"a\0"), encoding="utf-8")))


def test_stdin_over_the_bound_after_a_bad_line_is_over_the_bound(monkeypatch):
    """As read_stdin: all of the input was read before its first record was looked at."""
    monkeypatch.setenv("MIRROR_MAX_TEXT_BYTES", "100")
    stream = io.TextIOWrapper(io.BytesIO(b"bad\n" + b"x" * 200), encoding="utf-8")
    with pytest.raises(ResourceLimitError, match="<stdin>: more than the limit of 100 bytes"), \
            stdin_blocks(stream, block=8) as blocks:
        next(blocks)
        raise MirrorError("bad record")


def test_iter_lines_is_splitlines(tmp_path):
    text = "a\r\nb\rc\u2028d\n\ne"
    path = tmp_path / "t.txt"
    path.write_text(text, encoding="utf-8", newline="")
    assert list(iter_lines(path, block=2)) == list(iter_lines(path)) == read_text(path).splitlines()


def test_memory_is_a_block_not_the_file(tmp_path):
    path = tmp_path / "long.txt"
    line = b"LeftHand Grasp Knife\n"
    with open(path, "wb") as f:
        f.writelines(line * 8192 for _ in range(64))   # 11 MiB in all
    tracemalloc.start()
    try:
        n = sum(part.count("\n") for part in text_blocks(path, block=1 << 18))
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert n == 64 * 8192
    assert peak < 2 << 20, peak   # a few blocks of 256 KiB, not 11 MiB


def test_a_file_read_to_its_end_is_closed(tmp_path):
    path = tmp_path / "t.txt"
    path.write_text("a\nb\n")
    blocks = text_blocks(path, block=2)
    assert list(blocks) == ["a\n", "b\n"] and blocks.stream.closed
    with pytest.raises(MirrorError, match="the work's"), blocks:   # nothing more to read: the work's error stands
        raise MirrorError("the work's own error")

"""Reading logs that are cut off or damaged: `view` and `plot` open a truncated log up to its
last complete record and say where it was cut; anything that is not a log gets a message in
words and exit 1."""

import random
import re
import warnings

import pytest

from cli_helpers import hmt
from humoto_cli.log.reader import MAGIC, TruncatedLog, UnreadableLog, read_log
from humoto_cli.view.runs import LogError, load_run

LIBRARY_WORDS = ("opcode", "record has length", "()", "invalid magic", "struct", "Traceback")


@pytest.fixture(scope="module")
def log(tmp_path_factory):
    out = tmp_path_factory.mktemp("log") / "run.mcap"
    assert hmt("simulate", "wpg04/walk_forward", "-o", str(out)).exit_code == 0
    return out


def _load(path):
    """``(run or LogError, [warning messages])``."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            run = load_run(path)
        except LogError as exc:
            run = exc
    return run, [str(w.message) for w in caught if issubclass(w.category, TruncatedLog)]


def test_a_complete_log_reads_without_a_warning(log):
    run, warned = _load(log)
    assert run.steps == 74 + 1 and warned == []  # the control steps and the state after the last one


def test_a_log_cut_at_any_byte_opens_up_to_its_last_complete_step(log, tmp_path):
    full = load_run(log)
    data = log.read_bytes()
    cut_file = tmp_path / "cut.mcap"
    rng = random.Random(15)
    cuts = sorted({*rng.sample(range(len(data)), 60), 1, 8, 9, 30, len(data) // 2, len(data) - 30, len(data) - 1})
    opened = 0
    for cut in cuts:
        cut_file.write_bytes(data[:cut])
        run, warned = _load(cut_file)
        if isinstance(run, LogError):  # cut before the first step: an error in words
            assert not any(w in str(run) for w in LIBRARY_WORDS), (cut, str(run))
            continue
        opened += 1
        assert len(warned) == 1 and f"the log is cut off at byte {cut}" in warned[0], (cut, warned)
        assert 1 <= run.steps <= full.steps and run.states == full.states[:run.steps], cut
        if run.steps < full.steps:
            assert f"read up to t = {run.t[-1]:g} s" in warned[0], warned
    assert opened >= len(cuts) // 3  # the later half of the file holds every step


def test_view_and_plot_warn_where_the_log_was_cut(log, tmp_path):
    data = log.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) * 2 // 3])
    r = hmt("plot", str(cut), "-o", str(tmp_path / "cut.png"))
    assert r.exit_code == 0, r.stderr
    assert re.search(r"warning: .*cut\.mcap: the log is cut off at byte \d+ \(inside the record that starts at byte \d+\): "
                     r"read up to t = [\d.]+ s", r.stderr), r.stderr
    r = hmt("view", str(cut), "--html", str(tmp_path / "cut.html"))
    assert r.exit_code == 0 and "the log is cut off at byte" in r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cut.html", "cut.mcap", "cut.png"]


def _damaged(data: bytes) -> bytes:
    """``data`` with bytes in the middle of its chunk flipped."""
    middle = len(data) // 2
    return data[:middle] + bytes(b ^ 0xFF for b in data[middle:middle + 16]) + data[middle + 16:]


@pytest.mark.parametrize("content, message", [
    (b"", "the file is empty"),
    (b"hello, this is not a log\n" * 10, "not an MCAP file"),
    (bytes(random.Random(1).randrange(256) for _ in range(4096)), "not an MCAP file"),
    (MAGIC[:5], "the file ends at byte 5, inside the MCAP magic bytes"),
    (MAGIC + bytes(random.Random(2).randrange(256) for _ in range(4096)),
     "not a readable MCAP log: the log is cut off at byte 4104 (inside the record that starts at byte 8), before its header record"),
    (MAGIC + b"\x13" + (4861622028949057486).to_bytes(8, "little"),  # the "unknown (opcode 19) record has length ..."
     "not a readable MCAP log: the log is cut off at byte 17 (inside the record that starts at byte 8), before its header record"),
    (MAGIC + b"\x01\x30\x00", "not a readable MCAP log: the log is cut off at byte 11 (inside the record that starts at byte 8), before its header record"),
])
def test_what_is_not_a_log_gets_a_message_in_words(tmp_path, content, message):
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(content)
    for args in (["plot", str(bad), "-o", str(tmp_path / "f.png")], ["view", str(bad), "--html", str(tmp_path / "v.html")]):
        r = hmt(*args)
        assert r.exit_code == 1 and f"bad.mcap: cannot read the log: {message}" in r.stderr, r.stderr
        assert not any(w in r.stderr for w in LIBRARY_WORDS), r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.mcap"]


def test_a_damaged_chunk_is_read_up_to_the_damage(log, tmp_path):
    full = load_run(log)
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(_damaged(log.read_bytes()))
    run, warned = _load(bad)
    assert 1 <= run.steps < full.steps and run.states == full.states[:run.steps]
    assert len(warned) == 1 and "the log is damaged at byte" in warned[0] and "its content does not decode" in warned[0]
    r = hmt("plot", str(bad), "-o", str(tmp_path / "f.png"))
    assert r.exit_code == 0 and "warning:" in r.stderr and "damaged" in r.stderr and "Traceback" not in r.stderr


def test_the_reader_raises_its_own_error(tmp_path):
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"nothing")
    with open(bad, "rb") as f, pytest.raises(UnreadableLog, match="not an MCAP file"):
        read_log(f)

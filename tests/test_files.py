import os
import stat

import pytest

from dusty_cli.reading.files import write_atomic


def test_writes_the_text_and_leaves_no_temp_file(tmp_path):
    target = tmp_path / "deep" / "out.json"
    write_atomic(target, "hello\n")
    assert target.read_text() == "hello\n"
    assert os.listdir(target.parent) == ["out.json"]


def test_a_new_file_gets_the_usual_mode_and_a_replaced_one_keeps_its_own(tmp_path):
    umask = os.umask(0o022)
    try:
        fresh = tmp_path / "fresh.yaml"
        write_atomic(fresh, "a")
        assert stat.S_IMODE(fresh.stat().st_mode) == 0o644
        kept = tmp_path / "kept.yaml"
        kept.write_text("old")
        kept.chmod(0o600)
        write_atomic(kept, "new")
        assert stat.S_IMODE(kept.stat().st_mode) == 0o600 and kept.read_text() == "new"
    finally:
        os.umask(umask)


def test_a_failure_before_the_rename_keeps_the_old_file(tmp_path, monkeypatch):
    target = tmp_path / "policy.json"
    target.write_text("old")

    def broken_replace(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(OSError):
        write_atomic(target, "new")
    assert target.read_text() == "old"
    assert os.listdir(tmp_path) == ["policy.json"]


def test_an_existing_target_that_is_not_a_regular_file_is_refused_and_left(tmp_path):
    from dusty_cli.reading.files import NotARegularFile

    os.mkfifo(tmp_path / "fifo")
    (tmp_path / "dir").mkdir()
    for target, what in ((tmp_path / "fifo", "a FIFO (a named pipe)"), (tmp_path / "dir", "a directory")):
        with pytest.raises(NotARegularFile) as caught:
            write_atomic(target, "x")
        assert caught.value.strerror == f"it is {what}, not a regular file"
    assert stat.S_ISFIFO(os.stat(tmp_path / "fifo").st_mode) and list((tmp_path / "dir").iterdir()) == []
    assert sorted(os.listdir(tmp_path)) == ["dir", "fifo"]


def test_a_symbolic_link_is_written_through(tmp_path):
    (tmp_path / "real.json").write_text("old")
    (tmp_path / "link.json").symlink_to("real.json")
    write_atomic(tmp_path / "link.json", "new")
    assert (tmp_path / "link.json").is_symlink() and (tmp_path / "real.json").read_text() == "new"
    (tmp_path / "dangling.json").symlink_to("made.json")
    write_atomic(tmp_path / "dangling.json", "made")
    assert (tmp_path / "made.json").read_text() == "made"


def test_temp_files_of_dead_writers_are_removed_and_others_kept(tmp_path):
    (tmp_path / ".p.json.999999999.abc.tmp").write_text("dead")  # no such process
    (tmp_path / f".p.json.{os.getppid()}.abc.tmp").write_text("alive")
    (tmp_path / ".other.json.999999999.abc.tmp").write_text("another file's")
    write_atomic(tmp_path / "p.json", "x")
    assert sorted(os.listdir(tmp_path)) == sorted(
        [f".p.json.{os.getppid()}.abc.tmp", ".other.json.999999999.abc.tmp", "p.json"]
    )


def test_read_bounded_never_reads_past_the_limit(tmp_path):
    from dusty_cli.reading.files import NotARegularFile, TooBig, read_bounded

    (tmp_path / "small").write_bytes(b"12345")
    assert read_bounded(tmp_path / "small", 5) == (b"12345", True)
    with pytest.raises(TooBig) as caught:
        read_bounded(tmp_path / "small", 4)
    assert caught.value.size == 5
    with pytest.raises(TooBig) as caught:
        read_bounded("/dev/zero", 1000)
    assert caught.value.size is None
    os.mkfifo(tmp_path / "fifo")
    with pytest.raises(NotARegularFile):
        read_bounded(tmp_path / "fifo", 10, regular_only=True)  # refused without opening: never blocks

"""The one atomic writer and the input reader: nothing lost on a fault, nothing read that is not a file.

Every step of a write is made to fail in turn (creating the temporary, writing, fsync, the mode,
the rename, an interrupt in the middle): the old file must be intact and no temporary left. A
tiny tmpfs gives a real full disk where the test may mount one.
"""

from __future__ import annotations

import errno
import os
import stat
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from ozonav import files
from ozonav.errors import LimitError, OzonavError, PlanError
from ozonav.files import atomic_file, atomic_path, read_text, writable, write_bytes, write_text

OLD = b"the old file\n"


def _only(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


def test_write_creates_replaces_and_leaves_no_temporary(tmp_path):
    target = tmp_path / "plan.json"
    write_text(target, "one\n", PlanError, "plan")
    assert target.read_text() == "one\n" and _only(tmp_path) == ["plan.json"]
    write_text(target, "two\n", PlanError, "plan")
    assert target.read_text() == "two\n" and _only(tmp_path) == ["plan.json"]


def test_a_new_file_gets_the_usual_mode_and_a_replaced_file_keeps_its_own(tmp_path):
    umask = os.umask(0o022)
    try:
        write_bytes(tmp_path / "new", b"x")
        assert stat.S_IMODE((tmp_path / "new").stat().st_mode) == 0o644   # not mkstemp's 0600
        (tmp_path / "kept").write_bytes(OLD)
        (tmp_path / "kept").chmod(0o640)
        write_bytes(tmp_path / "kept", b"y")
        assert stat.S_IMODE((tmp_path / "kept").stat().st_mode) == 0o640
    finally:
        os.umask(umask)


def test_a_symbolic_link_stays_a_link_to_the_new_content(tmp_path):
    (tmp_path / "real.json").write_bytes(OLD)
    (tmp_path / "link.json").symlink_to("real.json")
    write_bytes(tmp_path / "link.json", b"new")
    assert (tmp_path / "link.json").is_symlink() and (tmp_path / "real.json").read_bytes() == b"new"


def test_a_character_device_is_written_directly_never_replaced():
    before = os.stat("/dev/null")
    write_bytes("/dev/null", b"discarded")
    after = os.stat("/dev/null")
    assert stat.S_ISCHR(after.st_mode) and after.st_ino == before.st_ino


class Boom(Exception):
    pass


def _fail(exc):
    def fail(*args, **kwargs):
        raise exc
    return fail


STEPS = {
    "create the temporary": ("tempfile.mkstemp", OSError(errno.EACCES, "Permission denied")),
    "fsync": ("os.fsync", OSError(errno.EIO, "Input/output error")),
    "set the mode": ("os.chmod", OSError(errno.EPERM, "Operation not permitted")),
    "rename": ("os.replace", OSError(errno.EXDEV, "Invalid cross-device link")),
    "an interrupt at the rename": ("os.replace", KeyboardInterrupt()),
    "a bug at fsync": ("os.fsync", Boom("injected")),
}


@pytest.mark.parametrize("step", STEPS)
def test_a_failure_at_any_step_keeps_the_old_file_and_no_temporary(step, tmp_path, monkeypatch):
    name, exc = STEPS[step]
    module, function = name.rsplit(".", 1)
    target = tmp_path / "plan.json"
    target.write_bytes(OLD)
    monkeypatch.setattr(f"{module}.{function}", _fail(exc))
    expected = PlanError if isinstance(exc, OSError) else type(exc)
    with pytest.raises(expected) as caught:
        write_text(target, "new content\n", PlanError, "plan")
    monkeypatch.undo()
    assert target.read_bytes() == OLD and _only(tmp_path) == ["plan.json"]
    if isinstance(exc, OSError):
        assert str(caught.value) == f"{target}: cannot write the plan file: {exc.strerror}"


@pytest.mark.parametrize("exc", [OSError(errno.ENOSPC, "No space left on device"), KeyboardInterrupt(), Boom()])
def test_a_failure_while_writing_keeps_the_old_file(exc, tmp_path):
    target = tmp_path / "x.png"
    target.write_bytes(OLD)
    with pytest.raises(OzonavError if isinstance(exc, OSError) else type(exc)):
        with atomic_file(target, OzonavError, "PNG") as f:
            f.write(b"half a PNG")
            raise exc
    assert target.read_bytes() == OLD and _only(tmp_path) == ["x.png"]


def test_atomic_path_keeps_the_extension_for_writers_that_look_at_it(tmp_path):
    with atomic_path(tmp_path / "run.gif") as tmp:
        assert tmp.endswith(".gif") and Path(tmp).parent == tmp_path
        Path(tmp).write_bytes(b"GIF89a")
    assert (tmp_path / "run.gif").read_bytes() == b"GIF89a" and _only(tmp_path) == ["run.gif"]


def test_writable_is_checked_before_work(tmp_path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(PlanError, match="cannot write the plan file: Not a directory"):
        writable(tmp_path / "file" / "plan.json", PlanError, "plan")
    with pytest.raises(OzonavError, match="it is a directory"):
        writable(tmp_path)
    writable(tmp_path / "plan.json")
    assert _only(tmp_path) == ["file"]


@pytest.fixture
def tiny_disk(tmp_path):
    """A 64 KB tmpfs (needs root and a kernel that lets this container mount; else skipped)."""
    mount = tmp_path / "tiny"
    mount.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(mount)],
                          capture_output=True, text=True)
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {done.stderr.strip() or done.returncode}")
    yield mount
    subprocess.run(["umount", str(mount)], check=False)


def test_a_full_disk_keeps_the_old_file(tiny_disk):
    target = tiny_disk / "plan.json"
    target.write_bytes(OLD)
    with pytest.raises(PlanError, match="cannot write the plan file: No space left on device"):
        write_bytes(target, b"x" * 200_000, PlanError, "plan")
    assert target.read_bytes() == OLD and _only(tiny_disk) == ["plan.json"]


# ------------------------------------------------------------------------------------------ reading

def test_a_byte_order_mark_is_accepted(tmp_path):
    (tmp_path / "m.txt").write_bytes(b"\xef\xbb\xbfhello")
    assert read_text(tmp_path / "m.txt", PlanError, "map") == "hello"


def test_devices_are_refused_without_reading():
    with pytest.raises(PlanError, match="/dev/zero: not a regular file .a character device.: give a plan file"):
        read_text("/dev/zero", PlanError, "plan")


def test_a_fifo_without_a_writer_is_refused_at_once(tmp_path):
    fifo = tmp_path / "plan.json"
    os.mkfifo(fifo)
    outcome = []
    reader = threading.Thread(target=lambda: outcome.append(_error_of(read_text, fifo, PlanError, "plan")),
                              daemon=True)
    reader.start()
    reader.join(timeout=10)
    assert not reader.is_alive(), "reading a FIFO blocked"
    assert "not a regular file (a FIFO)" in outcome[0]


def _error_of(fn, *args) -> str:
    try:
        fn(*args)
    except OzonavError as error:
        return str(error)
    return "no error"


def test_a_file_over_the_size_cap_is_a_limit_error(tmp_path, monkeypatch):
    monkeypatch.setattr(files, "MAX_FILE_BYTES", 1000)
    (tmp_path / "big.json").write_bytes(b" " * 1001)
    with pytest.raises(LimitError, match="big.json: the plan file is larger than"):
        read_text(tmp_path / "big.json", PlanError, "plan")
    (tmp_path / "ok.json").write_bytes(b" " * 1000)
    assert read_text(tmp_path / "ok.json", PlanError, "plan") == " " * 1000


def test_two_writers_of_one_file_leave_one_whole_version(tmp_path):
    # Two processes writing one --out once produced invalid JSON; now the last rename wins.
    target = tmp_path / "plan.json"
    texts = ['{"paths": [%s]}\n' % ",".join(["[[%d, 0]]" % k] * 20_000) for k in range(2)]
    code = ("import sys\nfrom ozonav.files import write_text\n"
            "for _ in range(20): write_text(sys.argv[1], open(sys.argv[2]).read())\n")
    for k, text in enumerate(texts):
        (tmp_path / f"in{k}").write_text(text)
    procs = [subprocess.Popen([sys.executable, "-c", code, str(target), str(tmp_path / f"in{k}")]) for k in range(2)]
    assert [p.wait(timeout=120) for p in procs] == [0, 0]
    assert target.read_text() in texts
    assert _only(tmp_path) == ["in0", "in1", "plan.json"]

"""Reading and writing the user's files: every failure is an OzoNav error that names the file.

Maps, scenarios, plans and site configurations are read through :func:`read_text` /
:func:`read_json`: only regular files up to :data:`~ozonav.limits.MAX_FILE_BYTES` (a device such
as ``/dev/zero`` or a FIFO is refused at once, never read or waited on), UTF-8 with or without a
byte-order mark.

Every file the project writes goes through one atomic writer (:func:`atomic_file`,
:func:`atomic_path`, :func:`write_text`): the bytes go to a temporary file in the target's
folder, are flushed and fsynced, and only then renamed over the target. A full disk, an
exception or a signal at any step leaves the old file as it was and no temporary behind; what
a SIGKILL leaves (``.NAME-xxxx.tmp.json``) the next write of that target removes. A replaced
file keeps its permissions and its owner (a write as root does not make it root's; another
user's file is refused to a non-root writer); a symbolic link to a file in the same folder stays
a link to the new content, a link to a file in another folder is refused.
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
import time
from collections.abc import Iterator
from pathlib import Path as FilePath
from typing import BinaryIO

from .errors import LimitError, OzonavError
from .limits import MAX_FILE_BYTES

#: Test hook: when this environment variable names a file, the writer creates that file once its
#: temporary is written and waits (up to a minute) before the rename, so that a test can send a
#: signal to a real process in the middle of a write.
PAUSE_ENV = "OZONAV_TEST_PAUSE_IN_WRITE"
#: A temporary beside a target, unlocked and older than this (seconds), is a killed write's: the
#: next write of that target removes it.
STALE_S = 2.0


def read_bytes(file: str | FilePath, error: type[OzonavError], what: str) -> bytes:
    """The bytes of a regular ``what`` file of at most :data:`MAX_FILE_BYTES`; failures raise ``error``.

    >>> from ozonav.errors import PlanError
    >>> read_bytes("/dev/zero", PlanError, "plan")
    Traceback (most recent call last):
    ozonav.errors.PlanError: /dev/zero: not a regular file (a character device): give a plan file
    """
    try:
        fd = os.open(file, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))  # a FIFO opens without waiting
    except FileNotFoundError:
        raise error(f"no such {what} file", path=file) from None
    except OSError as e:
        raise error(f"cannot read the {what} file: {e.strerror or e}", path=file) from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise error(f"cannot read the {what} file: Is a directory", path=file)
        if not stat.S_ISREG(info.st_mode):
            raise error(f"not a regular file ({_kind(info.st_mode)}): give a {what} file", path=file)
        if info.st_size > MAX_FILE_BYTES:
            raise _too_large(file, info.st_size, what)
        chunks, size = [], 0
        while size <= MAX_FILE_BYTES:                  # the file may grow while it is read
            chunk = os.read(fd, MAX_FILE_BYTES + 1 - size)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
        data = b"".join(chunks)
    except OSError as e:
        raise error(f"cannot read the {what} file: {e.strerror or e}", path=file) from None
    finally:
        os.close(fd)
    if len(data) > MAX_FILE_BYTES:
        raise _too_large(file, len(data), what)
    return data


def _kind(mode: int) -> str:
    kinds = ((stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
             (stat.S_ISFIFO, "a FIFO"), (stat.S_ISSOCK, "a socket"))
    return next((name for test, name in kinds if test(mode)), "not a file")


def _too_large(file, size: int, what: str) -> LimitError:
    return LimitError(f"the {what} file is larger than the {MAX_FILE_BYTES // 2**20} MB an input may have "
                      f"({size:,} bytes or more)", path=file)


def read_text(file: str | FilePath, error: type[OzonavError], what: str) -> str:
    """The UTF-8 text of a ``what`` file ("map", "plan", ...), a leading BOM dropped; failures raise ``error``.

    >>> from ozonav.errors import PlanError
    >>> read_text("/no/such/file.json", PlanError, "plan")
    Traceback (most recent call last):
    ozonav.errors.PlanError: /no/such/file.json: no such plan file
    """
    return decode_text(read_bytes(file, error, what), file, error, what)


def decode_text(data: bytes, file: str | FilePath, error: type[OzonavError], what: str) -> str:
    """The bytes of a ``what`` file as text (see :func:`read_text`)."""
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise error(f"the {what} file is not UTF-8 text", path=file) from None


def read_json(file: str | FilePath, error: type[OzonavError], what: str) -> object:
    """The JSON value of a ``what`` file, parsed (never evaluated); failures raise ``error``."""
    return parse_json(read_text(file, error, what), file, error, what)


def parse_json(text: str, file: str | FilePath, error: type[OzonavError], what: str) -> object:
    """The JSON value of the text of a ``what`` file (see :func:`read_json`)."""
    import json  # here, not at import: a command that reads no JSON file never loads it (start-up)
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        raise error(f"not valid JSON: {e.msg}", path=file, line=e.lineno) from None
    except RecursionError:
        raise error(f"not a {what}: the JSON is nested too deeply", path=file) from None
    except ValueError:  # Python refuses to convert integers of more than 4300 digits
        raise error(f"not a {what}: a number in it is too long to read", path=file) from None


def writable(file: str | FilePath, error: type[OzonavError] = OzonavError, what: str = "output") -> None:
    """Raise ``error`` now if ``file`` could not be written (checked before long work starts).

    Creates and removes a temporary file in the target's folder, the very step the writer takes.
    """
    with _errors(file, error, what):
        target = _target(file, error, what)
        if target.is_dir():
            raise error(f"cannot write the {what} file: it is a directory", path=file)
        if target.exists() and not target.is_file() and not _is_device(target):
            raise error(f"cannot write the {what} file: not a regular file", path=file)
        if not _is_device(target):
            fd, tmp = _temporary(target, ".tmp")
            os.close(fd)
            os.unlink(tmp)


@contextlib.contextmanager
def atomic_file(file: str | FilePath, error: type[OzonavError] = OzonavError,
                what: str = "output") -> Iterator[BinaryIO]:
    """A binary file object whose bytes replace ``file`` only when the ``with`` block ends cleanly.

    >>> import tempfile, pathlib
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> with atomic_file(folder / "a.txt") as f:
    ...     _ = f.write(b"new")
    >>> (folder / "a.txt").read_bytes(), sorted(p.name for p in folder.iterdir())
    (b'new', ['a.txt'])
    """
    with atomic_path(file, error, what) as tmp, _errors(file, error, what), open(tmp, "r+b") as f:
        yield f
        f.flush()


@contextlib.contextmanager
def atomic_path(file: str | FilePath, error: type[OzonavError] = OzonavError,
                what: str = "output") -> Iterator[str]:
    """The name of an empty temporary file (same folder and extension as ``file``) to write to.

    For writers that only take a file name (matplotlib's animation writer); when the block ends
    cleanly the temporary is fsynced and renamed over ``file``, otherwise it is removed. A
    character device (``/dev/null``, ``/dev/stdout``) is written directly: it is not a file to lose.
    """
    with _errors(file, error, what):
        target = _target(file, error, what)
    if _is_device(target):
        yield str(target)
        return
    tmp = lock = None
    try:
        with _errors(file, error, what):
            _remove_stale(target, ".tmp" + target.suffix)
            lock, tmp = _temporary(target, ".tmp" + target.suffix)
            _lock(lock)                    # held while the temporary is ours (see _remove_stale)
        with _errors(file, error, what):
            yield tmp
            _pause_for_tests()
            with open(tmp, "rb+") as f:
                os.fsync(f.fileno())
            _copy_mode(target, tmp)
            _copy_owner(target, tmp)
            os.replace(tmp, target)
            tmp = None
            _sync_folder(target.parent)
    finally:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
        if lock is not None:
            os.close(lock)


def write_bytes(file: str | FilePath, data: bytes, error: type[OzonavError] = OzonavError,
                what: str = "output") -> None:
    """Write ``data`` to ``file`` atomically; a missing folder, a read-only place or a full disk raise ``error``."""
    with atomic_file(file, error, what) as f:
        f.write(data)


def write_text(file: str | FilePath, text: str, error: type[OzonavError] = OzonavError,
               what: str = "output") -> None:
    """Write a ``what`` file as UTF-8 (``\\n`` line ends), atomically like :func:`write_bytes`."""
    write_bytes(file, text.encode("utf-8"), error, what)


@contextlib.contextmanager
def _errors(file, error: type[OzonavError], what: str) -> Iterator[None]:
    try:
        yield
    except OSError as e:
        raise error(f"cannot write the {what} file: {e.strerror or e}", path=file) from None


def _target(file: str | FilePath, error: type[OzonavError], what: str) -> FilePath:
    """The file a write replaces: a symbolic link's target in the same folder, so that the link
    stays a link. A link to a file in another folder is refused: replacing a file elsewhere (a
    shared file, a system file) through a link is not what writing ``--out link`` should do."""
    target = FilePath(os.path.realpath(file))
    if os.path.islink(file) and target.parent != FilePath(os.path.realpath(os.path.dirname(os.path.abspath(file)))):
        raise error(f"cannot write the {what} file: it is a symbolic link to {target}, in another folder; "
                    f"write to that file by its own name, or remove the link", path=file)
    return target


def _temporary(target: FilePath, suffix: str) -> tuple[int, str]:
    """A new empty temporary file beside ``target``: (descriptor, name)."""
    import tempfile  # only when writing: it loads shutil, random and the compressors (start-up)
    return tempfile.mkstemp(prefix=f".{target.stem[:40]}-", suffix=suffix, dir=target.parent)


def _lock(fd: int) -> None:
    """Hold an exclusive lock on a temporary for as long as this process writes it."""
    try:
        import fcntl
    except ImportError:            # not on POSIX: stale temporaries stay until removed by hand
        return
    with contextlib.suppress(OSError):
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)


def _remove_stale(target: FilePath, suffix: str) -> None:
    """Remove the temporaries a killed writer of ``target`` left beside it (``.NAME-xxxx.tmp.json``).

    A temporary whose lock nobody holds (its writer is gone: the kernel drops a dead process's
    locks) and that is older than :data:`STALE_S` is removed; a live writer's is left alone.
    """
    try:
        import fcntl
    except ImportError:
        return
    prefix = f".{target.stem[:40]}-"
    with contextlib.suppress(OSError):
        for entry in os.scandir(target.parent):
            name = entry.name
            if not (name.startswith(prefix) and name.endswith(suffix) and entry.is_file(follow_symlinks=False)):
                continue
            if time.time() - entry.stat(follow_symlinks=False).st_mtime < STALE_S:
                continue
            with contextlib.suppress(OSError):
                fd = os.open(entry.path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)     # raises while its writer lives
                    os.unlink(entry.path)
                finally:
                    os.close(fd)


def _is_device(target: FilePath) -> bool:
    try:
        return stat.S_ISCHR(os.stat(target).st_mode)
    except OSError:
        return False


def _copy_mode(target: FilePath, tmp: str) -> None:
    """The permissions the file has (or a new file would get), not the temporary's 0600."""
    try:
        mode = stat.S_IMODE(os.stat(target).st_mode)
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    os.chmod(tmp, mode)


def _copy_owner(target: FilePath, tmp: str) -> None:
    """The owner and group the file has, not the writer's: a write never hands a file to its writer.

    Only root may give a file to another user; anyone else replacing another user's file is
    refused (the file stays as it was) rather than taking it over.
    """
    try:
        old = os.stat(target)
    except FileNotFoundError:
        return
    new = os.stat(tmp)
    if not hasattr(os, "chown") or (old.st_uid, old.st_gid) == (new.st_uid, new.st_gid):
        return
    try:
        os.chown(tmp, old.st_uid, old.st_gid)
    except PermissionError:
        if old.st_uid != new.st_uid:
            raise PermissionError(errno.EPERM, f"it belongs to another user (uid {old.st_uid}), and replacing "
                                               f"it would make it yours") from None
        with contextlib.suppress(OSError):
            os.chown(tmp, -1, old.st_gid)        # a group this user is not in: the user's own group


def _sync_folder(folder: FilePath) -> None:
    """Make the rename itself durable (best effort: some systems cannot open a folder)."""
    with contextlib.suppress(OSError):
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def _pause_for_tests() -> None:
    marker = os.environ.get(PAUSE_ENV)
    if marker:
        FilePath(marker).touch()
        time.sleep(60)


__all__ = ["read_bytes", "read_text", "decode_text", "read_json", "parse_json", "writable", "atomic_file", "atomic_path", "write_bytes",
           "write_text", "PAUSE_ENV"]

"""Output files written atomically: a temporary file beside the target, renamed over it.

One line per failure naming the field and the path (``ResultFileError``); FIFOs,
devices and ``/dev/stdout`` are written into, never replaced; every destination can be
checked before any work (:func:`check_writable`, :func:`check_writable_dir`).
"""

from __future__ import annotations

import errno
import os
import re
import stat
import sys
import tempfile
from pathlib import Path

from .errors import ResultFileError

__all__ = [
    "is_stdout",
    "atomic_write_bytes",
    "atomic_write_text",
    "check_writable",
    "check_writable_dir",
]


def _cannot(field: str, path: str | Path, exc: OSError) -> str:
    """One line for a failed write: the field, the path and the reason."""
    return f"{field}: cannot write {str(path)!r}: {exc.strerror or exc}"


def _umask_mode() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def atomic_write_text(path: str | Path, text: str, field: str = "output") -> None:
    """Write ``text`` (UTF-8) to ``path``; see :func:`atomic_write_bytes`."""
    atomic_write_bytes(path, text.encode("utf-8"), field)


#: paths that name an already open file descriptor, never a file to replace
_DESCRIPTOR = re.compile(r"^/(dev/(stdout|stderr|fd/\d+)|proc/[^/]+/fd/\d+)$")


def _own_fd(path: Path) -> int | None:
    """The descriptor of this process that ``path`` names (``/dev/stdout`` is 1), or None."""
    m = re.match(r"^/(?:dev/(stdout|stderr|fd/(\d+))|proc/(self|\d+)/fd/(\d+))$", str(path))
    if not m:
        return None
    if m[1] in ("stdout", "stderr"):
        return 1 if m[1] == "stdout" else 2
    if m[3] is not None and m[3] not in ("self", str(os.getpid())):
        return None  # another process's descriptor: opened like any file
    return int(m[2] or m[4])


def is_stdout(path: str | Path) -> bool:
    """Whether writing ``path`` writes this process's standard output: ``/dev/stdout``,
    ``/dev/fd/1``, ``/proc/self/fd/1``, or any path to the very file, pipe or device
    stdout is (by device and inode, a symlink included)."""
    if _own_fd(Path(os.path.abspath(path))) == 1:
        return True
    try:
        st, out = os.stat(path), os.fstat(1)
    except (OSError, ValueError):
        return False
    return (st.st_dev, st.st_ino) == (out.st_dev, out.st_ino)


def _write_fd(fd: int, data: bytes) -> None:
    """Write all of ``data`` to an open descriptor, after Python's own buffered output."""
    for stream in (sys.stdout, sys.stderr):
        try:
            if stream is not None and stream.fileno() == fd:
                stream.flush()
        except (AttributeError, OSError, ValueError):
            pass  # a replaced stream without a descriptor (e.g. under pytest's capsys)
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view) :]


def _target(path: str | Path, field: str) -> tuple[Path, os.stat_result | None, bool]:
    """Where a write to ``path`` lands: ``(file, its stat or None, write straight in)``.

    A symlink's final target is the file; a descriptor path (``/dev/stdout``) or a
    non-regular file (FIFO, device) is written straight into, never renamed over.
    """
    if str(path) == "":
        raise ResultFileError(f"{field}: the output path is empty")
    p = Path(path)
    try:
        st: os.stat_result | None = os.stat(p)  # follows symlinks, also /proc's
    except FileNotFoundError:
        st = None
    except OSError as exc:  # e.g. a symlink loop, a component that is not a directory
        raise ResultFileError(
            f"{field}: cannot write {str(path)!r}: {exc.strerror or exc}"
        ) from None
    if st is not None and stat.S_ISDIR(st.st_mode):
        raise ResultFileError(f"{field}: {str(path)!r} is a directory")
    if _DESCRIPTOR.match(os.path.abspath(p)) or (st is not None and not stat.S_ISREG(st.st_mode)):
        return p, st, True
    if p.is_symlink():
        p = Path(os.path.realpath(p))
    return p, st, False


def _probe_dir(directory: Path, path: str | Path, field: str) -> None:
    """Create (and remove) a temporary file in ``directory``: the rename will work there."""
    try:
        fd, tmp = tempfile.mkstemp(prefix=".colift-probe.", suffix=".tmp", dir=directory)
    except OSError as exc:
        raise ResultFileError(
            f"{field}: cannot write {str(path)!r}: cannot create a file in directory "
            f"{str(directory)!r}: {exc.strerror or exc}"
        ) from None
    os.close(fd)
    try:
        os.unlink(tmp)
    except OSError as exc:
        raise ResultFileError(
            f"{field}: cannot write {str(path)!r}: directory {str(directory)!r} does not let "
            f"files be removed: {exc.strerror or exc}"
        ) from None


def _probe_device(target: Path, st: os.stat_result, path: str | Path, field: str) -> None:
    """A zero-length write into a character device or one of our own descriptors: the
    driver answers it as it will answer the data (``/dev/full`` says "No space left on
    device" at once; a terminal, ``/dev/null``, a pipe and a regular file take it and
    change nothing). A FIFO is not opened here: opening it for writing blocks until a
    reader comes, and closing it again would end that reader's input."""
    fd = _own_fd(Path(os.path.abspath(target)))
    try:
        if fd is not None:
            os.write(fd, b"")
        elif stat.S_ISCHR(st.st_mode):
            dev = os.open(target, os.O_WRONLY | os.O_NONBLOCK | os.O_NOCTTY)
            try:
                os.write(dev, b"")
            finally:
                os.close(dev)
    except OSError as exc:
        raise ResultFileError(_cannot(field, path, exc)) from None


def check_writable(path: str | Path, field: str = "output") -> None:
    """Fail early, before any long computation, if ``path`` cannot be written.

    * a symlink is followed: its target is what gets written (the link stays);
    * a FIFO, a character device or another non-regular file is written straight
      into (never replaced): it must be writable, and a character device or a
      descriptor of this process (``/dev/stdout``) must take a zero-length write
      (:func:`_probe_device`: ``/dev/full`` refuses it);
    * a regular file or a new name is replaced atomically: a temporary file is
      created (and removed) in its directory right now, and an existing file must
      not be immutable or append-only (``chattr +i`` / ``+a``).

    The final write is :func:`atomic_write_bytes`.
    """
    target, st, direct = _target(path, field)
    if direct:
        if st is None:
            raise ResultFileError(f"{field}: cannot write {str(path)!r}: no such open file")
        if not os.access(target, os.W_OK):
            raise ResultFileError(f"{field}: cannot write {str(path)!r}: permission denied")
        _probe_device(target, st, path, field)
        return
    parent = target.parent
    if not parent.is_dir():
        raise ResultFileError(
            f"{field}: cannot write {str(path)!r}: directory {str(parent)!r} does not exist"
        )
    if st is not None:
        try:  # opening for writing changes nothing; it fails on an immutable file
            os.close(os.open(target, os.O_WRONLY))
        except PermissionError as exc:
            if exc.errno == errno.EPERM:  # chattr +i or +a: rename would fail as well
                raise ResultFileError(
                    f"{field}: cannot replace {str(path)!r}: {exc.strerror or exc} "
                    "(the file is immutable or append-only)"
                ) from None
        except OSError:
            pass  # e.g. read-only permission bits: the rename still replaces it
    _probe_dir(parent, path, field)


def check_writable_dir(path: str | Path, field: str = "out") -> None:
    """Fail early if files cannot be written into directory ``path`` (made if missing)."""
    if str(path) == "":
        raise ResultFileError(f"{field}: the output directory is empty")
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise ResultFileError(f"{field}: {str(path)!r} exists and is not a directory")
    existing = p
    while not existing.exists():  # the nearest ancestor that exists is where it is made
        if existing.is_symlink():
            raise ResultFileError(f"{field}: {str(path)!r} is a dangling symlink")
        existing = existing.parent
    if not existing.is_dir():
        raise ResultFileError(
            f"{field}: cannot create directory {str(path)!r}: {str(existing)!r} is not a directory"
        )
    _probe_dir(existing, path, field)


def atomic_write_bytes(path: str | Path, data: bytes, field: str = "output") -> None:
    """Write ``data`` to ``path``: never half a file, never a device replaced.

    A regular file (or a new one) is written to a temporary file in the same
    directory and renamed over it; a symlink's target is written that way and the
    link stays; a FIFO or device (``/dev/stdout``) is written straight into.

    Raises
    ------
    ResultFileError
        Naming the path and the system's reason (e.g. no space left on device).
    """
    target, _, direct = _target(path, field)
    if direct:
        fd = _own_fd(Path(os.path.abspath(target)))
        try:
            if fd is not None:  # /dev/stdout: our own descriptor 1, at its own offset
                _write_fd(fd, data)
                return
            with open(target, "ab") as fh:  # a FIFO, a device: straight into it
                fh.write(data)
        except OSError as exc:
            raise ResultFileError(
                f"{field}: cannot write {str(path)!r}: {exc.strerror or exc}"
            ) from None
        return
    try:
        fd, tmp = tempfile.mkstemp(
            prefix=f".{target.name}.", suffix=".tmp", dir=target.parent or "."
        )
    except OSError as exc:
        raise ResultFileError(
            f"{field}: cannot write {str(path)!r}: {exc.strerror or exc}"
        ) from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.chmod(tmp, _umask_mode())
        os.replace(tmp, target)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise ResultFileError(
            f"{field}: cannot write {str(path)!r}: {exc.strerror or exc}"
        ) from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise

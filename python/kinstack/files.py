"""Reading and writing files safely: the one place where kinstack checks what it reads and how it writes.

- :func:`read_text` reads a file the user named (a scenario, a sweep) only when it is a regular
  file of a bounded size, so a directory, a FIFO (which blocks) or ``/dev/zero`` (which never
  ends) gets a :class:`~kinstack.FileError` naming it instead of a hang.
- :func:`plain_name` checks a name that a file gives to an output (a scenario's ``name``): a
  plain file name, so that nothing a file says can move a write outside the folder the user chose.
- :func:`atomic_write` writes to a temporary name in the destination folder and renames it
  only when the whole file is written: a full disk leaves the previous file (or none), never a
  truncated one presented as a result, and the error names the file.
- :func:`write_folder` writes a folder of results (a ROS 2 bag) beside its destination and
  moves it there when complete, replacing only a folder of kinstack's own and deleting no file
  it did not write.
- :func:`preallocate` reserves a memory-mapped file's blocks on disk up front, so that a full
  disk is an error when the file is created instead of a SIGBUS when a page is written.
- :func:`package_file` finds the file a URDF names (``package://``, ``file://`` or relative): the
  one resolver of collision meshes, the viewer's meshes and the MuJoCo plant's.
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import stat
import tempfile
from pathlib import Path

from kinstack._core import FileError, InvalidArgumentError

# Files are created with mkstemp (mode 0600); they get the mode open() would have given them.
_UMASK = os.umask(0o022)
os.umask(_UMASK)

# A name of an output folder or file: letters, digits and ._- (not starting with a dot), at most
# 100 characters. Scenario names are shorter than that.
_PLAIN_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]{0,99}")


def plain_name(name: str, what: str) -> str:
    """``name`` when it is a plain file name (letters, digits, ``_``, ``.``, ``-``; not ``.``/``..``,
    no separator); otherwise an :class:`~kinstack.InvalidArgumentError` that says so."""
    if not isinstance(name, str) or not _PLAIN_NAME.fullmatch(name):
        raise InvalidArgumentError(
            f"{what}: expected a plain name (letters, digits, '_', '.', '-', at most 100 characters, not "
            f"starting with '.'; it names output files), received {name!r}")
    return name


def read_text(path, what: str, max_bytes: int) -> str:
    """The UTF-8 text of ``path``, a regular file of at most ``max_bytes`` bytes."""
    path = Path(path)
    try:
        st = path.stat()
    except FileNotFoundError:
        raise FileError(f"{what} '{path}' does not exist") from None
    except OSError as e:
        raise FileError(f"{what} '{path}' cannot be read: {e.strerror}") from None
    if stat.S_ISDIR(st.st_mode):
        raise FileError(f"{what} '{path}' is a directory, not a file")
    if not stat.S_ISREG(st.st_mode):
        raise FileError(f"{what} '{path}' is not a regular file (a device, FIFO or socket)")
    if st.st_size > max_bytes:
        raise FileError(f"{what} '{path}' has {st.st_size} bytes, more than the {max_bytes} accepted")
    try:
        data = path.read_bytes()
    except OSError as e:
        raise FileError(f"{what} '{path}' cannot be read: {e.strerror}") from None
    if len(data) > max_bytes:  # grew since the stat
        raise FileError(f"{what} '{path}' has more than the {max_bytes} bytes accepted")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise FileError(f"{what} '{path}': not UTF-8 text (byte {e.start}: {e.reason})") from None


def _write_error(path: Path, e: OSError) -> FileError:
    reason = "no space left on device" if e.errno in (errno.ENOSPC, errno.EDQUOT, errno.EFBIG) else (e.strerror or str(e))
    return FileError(f"cannot write '{path}': {reason}")


def output_folder(path, what: str = "output folder") -> Path:
    """``path`` created as a folder (with its parents), or a :class:`~kinstack.FileError` naming
    it when that is impossible (a file is in the way, a read-only or special file system)."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise FileError(f"{what} '{path}' exists and is not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = tempfile.NamedTemporaryFile(dir=path, prefix=".kinstack-probe-", delete=True)
        probe.close()
    except OSError as e:
        raise FileError(f"{what} '{path}' cannot be written: {e.strerror or e}") from None
    return path


@contextlib.contextmanager
def atomic_write(path, mode: str = "w"):
    """Opens a temporary file beside ``path`` (``mode`` "w" or "wb"); on success it replaces
    ``path`` at once, on any error it is removed and ``path`` is left as it was. An ``OSError``
    while writing becomes a :class:`~kinstack.FileError` naming ``path``."""
    path = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    except OSError as e:
        raise _write_error(path, e) from None
    try:
        with os.fdopen(fd, mode, **({} if "b" in mode else {"encoding": "utf-8", "newline": ""})) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o666 & ~_UMASK)
        os.replace(tmp, path)
    except OSError as e:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise _write_error(path, e) from None
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def write_text(path, text: str) -> Path:
    """Writes ``text`` to ``path`` through :func:`atomic_write`."""
    with atomic_write(path) as f:
        f.write(text)
    return Path(path)


def preallocate(path) -> None:
    """Reserves every block of ``path`` (a file just sized for a memory map) on its disk."""
    path = Path(path)
    size = path.stat().st_size
    fd = os.open(path, os.O_RDWR)
    try:
        os.posix_fallocate(fd, 0, max(size, 1))
    except OSError as e:
        if e.errno not in (errno.EOPNOTSUPP, errno.EINVAL):  # a file system without fallocate: as before
            raise _write_error(path, e) from None
    finally:
        os.close(fd)


def _check_replaceable(target: Path, owns, force: bool, what: str) -> set[str] | None:
    """The files of ``target`` that may be replaced (None: it does not exist yet), or a
    :class:`~kinstack.FileError` saying why it may not be."""
    if target.is_symlink():
        raise FileError(f"{what} '{target}' is a symbolic link: give a real folder")
    if not target.exists():
        return None
    if not target.is_dir():
        raise FileError(f"{what} '{target}' exists and is not a folder")
    own = owns(target)
    if own is None:
        raise FileError(f"{what} '{target}' exists and was not written by kinstack: give a new folder "
                        "(nothing in it is deleted)")
    others = sorted(p.name for p in target.iterdir() if p.name not in own)
    if others and not force:
        raise FileError(f"{what} '{target}' holds files kinstack did not write ({', '.join(others[:3])}"
                        f"{', ...' if len(others) > 3 else ''}): give a new folder, or --force to replace "
                        "only kinstack's files in it")
    return own


def write_folder(target, write, owns, force: bool = False, what: str = "output folder") -> bool:
    """Writes a folder whole, then puts it at ``target``, deleting nothing that kinstack did
    not write: ``write(path)`` fills ``path`` (a new folder beside ``target``; it does not exist
    yet); ``owns(folder)`` names the files of an existing folder that kinstack wrote (None: not
    kinstack's, which is never replaced). An existing folder of kinstack's is replaced when it
    holds nothing else, or with ``force`` (its other files kept). An interruption or an error
    while writing leaves ``target`` as it was. True when a previous folder was replaced."""
    target = Path(target)
    _check_replaceable(target, owns, force, what)
    if not target.parent.is_dir():
        raise FileError(f"{what}: the folder of '{target}' does not exist")
    try:
        work = Path(tempfile.mkdtemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp"))
    except OSError as e:
        raise _write_error(target, e) from None
    try:
        new = work / target.name
        write(new)
        own = _check_replaceable(target, owns, force, what)  # again: it may have appeared meanwhile
        try:
            if own is None:
                os.rename(new, target)
            elif set(own) >= {p.name for p in target.iterdir()}:  # only kinstack's: swapped whole
                os.rename(target, work / "previous")
                os.rename(new, target)
            else:  # --force beside other files: kinstack's replaced one by one, the others kept
                files = sorted(new.iterdir(), key=lambda p: p.name == "metadata.yaml")  # the index last
                for p in files:
                    os.replace(p, target / p.name)
                for name in own - {p.name for p in files}:  # kinstack's previous files the new one has not
                    with contextlib.suppress(FileNotFoundError):
                        (target / name).unlink()
        except OSError as e:
            raise _write_error(target, e) from None
        return own is not None
    finally:
        import shutil

        shutil.rmtree(work, ignore_errors=True)  # holds only what this call wrote (and a replaced folder of kinstack's)


def package_file(filename: str, urdf: Path | str | None = None, package_dirs=()) -> Path | None:
    """The existing file a URDF's ``filename`` names, or None.

    ``package://pkg/rel`` is looked up under each of ``package_dirs`` (the caller's folders first),
    then the URDF's folder and each of its parents; under each root, ``root/pkg/rel``, then
    ``root/share/pkg/rel`` (an install prefix), then ``root/rel`` (a root that is the package
    itself). ``file:///abs`` is that path; any other name is relative to the URDF's folder."""
    urdf = Path(urdf) if urdf is not None else None
    if filename.startswith("file://"):
        candidates = [Path(filename[len("file://"):])]
    elif filename.startswith("package://"):
        pkg, _, rel = filename[len("package://"):].partition("/")
        roots = [Path(d) for d in package_dirs] + ([urdf.parent, *urdf.parents] if urdf is not None else [])
        candidates = [c for root in roots for c in (root / pkg / rel, root / "share" / pkg / rel, root / rel)]
    else:
        p = Path(filename)
        candidates = [p if p.is_absolute() or urdf is None else urdf.parent / p]
    return next((c for c in candidates if c.is_file()), None)

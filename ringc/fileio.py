"""Output that is either all written or not at all.

Every file ringc writes goes through `write_bytes`. Each is first written to a
temporary name unique to the process (beside the target, so the final rename is
atomic on the same filesystem). Inside `transaction()` (the CLI opens one per
command) nothing reaches its final name until the command succeeds: then every
file is renamed in place while holding a lock on each output folder, so two
commands writing into one folder leave one complete, consistent set. If the
command fails or is interrupted, its temporary files and the folders it created
are removed and earlier results stay as they were."""
from __future__ import annotations

import contextlib
import fcntl
import io
import json
import os
import tempfile
from pathlib import Path

import numpy as np

from .signals import held, raise_if_signalled


class _Transaction:
    def __init__(self) -> None:
        self.staged: list[tuple[Path, Path]] = []    # (temporary, final)
        self.what: dict[Path, str] = {}               # final (absolute) -> what the caller said it is
        self.removals: list[Path] = []                # stale outputs to delete at commit
        self.created_dirs: list[Path] = []

    def commit(self) -> None:
        raise_if_signalled()       # a Ctrl-C Python dropped (in a finalizer) still writes nothing
        folders = sorted({final.parent for _, final in self.staged} | {p.parent for p in self.removals})
        with contextlib.ExitStack() as locks:
            for folder in folders:
                locks.enter_context(_folder_lock(folder))
            self._check_targets()
            for tmp, final in self.staged:
                os.replace(tmp, final)
            for path in self.removals:
                path.unlink(missing_ok=True)
        self.staged.clear()
        self.what.clear()
        self.removals.clear()

    def _check_targets(self) -> None:
        """Every final name can take its file (none is a folder, every folder writable) before the
        first rename, so a command fails whole, naming the user's path, not a temporary one."""
        from .errors import OutputError

        for _, final in self.staged:
            if final.is_dir():
                raise OutputError(f"{final}: cannot write this file: a folder has that name (nothing was written)")
            kind = _not_regular(final)
            if kind:
                raise OutputError(f"{final}: expected a regular file to replace (it is {kind}: ringc never replaces "
                                  "one; give another path) (nothing was written)")
            if not os.access(final.parent, os.W_OK | os.X_OK):
                raise OutputError(f"{final}: cannot write into {final.parent} (nothing was written)")

    def stage(self, tmp: Path, final: Path, what: str | None) -> None:
        """Two outputs of one command on one path would leave only the last: refuse it, naming both."""
        from .errors import OutputError

        key = _same_file_key(final)
        if key in self.what:
            tmp.unlink(missing_ok=True)
            raise OutputError(f"{final}: two outputs of this command go to this one file ({self.what[key]} and "
                              f"{what or 'another output'}); give each its own path (nothing was written)")
        self.what[key] = what or "an output"
        self.staged.append((tmp, final))

    def rollback(self) -> None:
        for tmp, _ in self.staged:
            with contextlib.suppress(OSError):
                tmp.unlink()
        for folder in reversed(self.created_dirs):
            with contextlib.suppress(OSError):
                folder.rmdir()        # only if empty: never removes a user's files
        self.staged.clear()


_active: _Transaction | None = None


def _read_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_UMASK = _read_umask()     # once, at import: os.umask is process-wide and set-and-restore is not thread-safe


@contextlib.contextmanager
def transaction():
    """All writes inside reach their final names together at the end, or none do."""
    global _active
    if _active is not None:          # nested: the outer one decides
        yield _active
        return
    _active = _Transaction()
    try:
        yield _active
        _active.commit()
    except BaseException:
        _active.rollback()
        raise
    finally:
        _active = None


@contextlib.contextmanager
def _folder_lock(folder: Path):
    """flock on the folder itself (Linux allows it on a directory): no lock file is left behind."""
    fd = os.open(folder, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def _missing_parents(path: Path) -> tuple[list[Path], Path]:
    """(the folders mkdir -p would create, deepest first; the nearest path that exists)."""
    missing, probe = [], path
    while not probe.exists() and probe != probe.parent:
        missing.append(probe)
        probe = probe.parent
    return missing, probe


def make_dir(path: str | Path) -> Path:
    """mkdir -p that remembers what it created, so a failed command removes it again."""
    path = Path(path)
    missing, _ = _missing_parents(path)
    path.mkdir(parents=True, exist_ok=True)
    if _active is not None:
        _active.created_dirs += reversed(missing)
    return path


def _refuse_control_characters(path: Path) -> None:
    """A newline or other control character in a path is a typing accident (a pasted -o), never
    a name anyone wants on disk."""
    from .errors import OutputError

    if any(ord(c) < 32 or ord(c) == 127 for c in str(path)):
        raise OutputError(f"{str(path)!r}: expected a path without control characters (a newline or tab was typed "
                          "into it?)")


def _same_file_key(path: Path) -> Path:
    """One key for every spelling of a path (`x`, `./x`, `dir/../x`): the real folder plus the name."""
    path = Path(path)
    return Path(os.path.realpath(path.parent)) / path.name


def _kind_of(mode: int) -> str:
    import stat

    for test, name in ((stat.S_ISLNK, "a symbolic link"), (stat.S_ISDIR, "a folder"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def _not_regular(path: Path) -> str:
    """'' when `path` does not exist or is a regular file; else what it is (a symlink is not followed:
    replacing the link would cut it, writing through it would write wherever it points)."""
    import stat

    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        return ""
    except OSError as exc:
        return f"unreadable ({exc.strerror})"
    return "" if stat.S_ISREG(mode) else _kind_of(mode)


def is_stream_target(path: str | Path) -> bool:
    """True for '-' (stdout) or an existing FIFO or character device (following links: /dev/stdout)
    that the user named on purpose: a command that streams its output may write there instead of
    staging a file (which would replace the device or pipe)."""
    import stat

    if str(path) == "-":
        return True
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return False
    return stat.S_ISFIFO(mode) or stat.S_ISCHR(mode)


def output_name(folder: Path, name: str, what: str) -> Path:
    """folder / name for a name taken from an input file (a ring, spec or joint name): refused when it
    is not one plain file name (empty, '.', '..', a '/' or '\\', absolute, control characters), so
    names from inputs never leave the output folder. `what` names where the name came from
    ("placement.json: rings[0].name")."""
    from .errors import InputError, Problem

    problem = ""
    if not isinstance(name, str) or not name:
        problem = "it is empty"
    elif name in (".", ".."):
        problem = "it names a folder"
    elif "/" in name or "\\" in name or os.path.isabs(name):
        problem = "it holds a path separator"
    elif any(ord(c) < 32 or ord(c) == 127 for c in name):
        problem = "it holds a control character"
    if problem:
        raise InputError([Problem(what, None, None, "", f"expected a plain file name to name an output in {folder} "
                                                        f"({problem}; got {name!r})")])
    return Path(folder) / name


def check_distinct_outputs(named: dict[str, str | Path | None]) -> None:
    """Before any work: no two of these outputs (option -> path) are one file, e.g. `--stats x
    --angle-out x` (the second would replace the first). Unset (None) and '-' entries are skipped."""
    from .errors import OutputError

    seen: dict[Path, str] = {}
    for option, path in named.items():
        if path is None or str(path) == "-":
            continue
        key = _same_file_key(Path(path))
        if key in seen:
            raise OutputError(f"{path}: {seen[key]} and {option} name one file; give each its own path")
        seen[key] = option


def check_output_dir(path: str | Path, what: str = "output folder") -> None:
    """Before any work: the folder exists and is writable, or can be created."""
    from .errors import OutputError

    path = Path(path)
    _refuse_control_characters(path)
    if path.exists() and not path.is_dir():
        kind = _not_regular(path)
        raise OutputError(f"{path}: expected an {what} (it is {kind or 'a file'}); give another -o")
    _, probe = _missing_parents(path)
    if not probe.is_dir():
        raise OutputError(f"{path}: cannot create the {what}: {probe} is a file")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise OutputError(f"{path}: cannot write the {what}: {probe} is not writable")


def check_output_file(path: str | Path) -> None:
    from .errors import OutputError

    path = Path(path)
    _refuse_control_characters(path)
    if path.is_dir():
        raise OutputError(f"{path}: expected a file to write (it is a folder)")
    kind = _not_regular(path)
    if kind:
        raise OutputError(f"{path}: expected a regular file to write (it is {kind}: ringc never replaces one; "
                          "give another path)")
    check_output_dir(path.parent, "folder")
    if path.exists() and not os.access(path, os.W_OK):
        raise OutputError(f"{path}: cannot overwrite it (read-only)")


def check_input_file(path: str | Path, max_bytes: int, what: str, error=None) -> int:
    """The size of a user's input file, refusing what is not a regular file (a FIFO would block,
    /dev/zero never ends), a missing file or one larger than `max_bytes`."""
    import stat

    from .errors import InputError, Problem

    error = error or InputError
    file = str(path)

    def fail(message: str):
        return error([Problem(file, None, None, "", message)])

    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise fail(f"expected {what} (no such file)") from None
    except (OSError, ValueError) as exc:
        raise fail(f"cannot read {what}: {getattr(exc, 'strerror', None) or exc}") from None
    if stat.S_ISDIR(info.st_mode):
        raise fail(f"expected {what} (it is a folder)")
    if not stat.S_ISREG(info.st_mode):
        raise fail(f"expected {what} (it is a device, pipe or socket, not a regular file)")
    if info.st_size > max_bytes:
        raise fail(f"expected {what} of at most {max_bytes // 2**20} MiB (got {info.st_size / 2**20:.1f} MiB)")
    return info.st_size


def read_input_text(path: str | Path, max_bytes: int, what: str, error=None) -> str:
    """Read a user's input file as UTF-8, refusing what is not a regular file (a FIFO
    would block, /dev/zero never ends) or is larger than `max_bytes`."""
    from .errors import InputError, Problem

    error = error or InputError
    file = str(path)

    def fail(message: str):
        return error([Problem(file, None, None, "", message)])

    check_input_file(path, max_bytes, what, error)
    try:
        with open(path, "rb") as handle:
            data = handle.read(max_bytes + 1)
    except OSError as exc:
        raise fail(f"cannot read {what}: {exc.strerror}") from None
    if len(data) > max_bytes:            # it grew since the stat
        raise fail(f"expected {what} of at most {max_bytes // 2**20} MiB")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise fail(f"expected UTF-8 text ({exc.reason} at byte {exc.start})") from None


def write_bytes(path: str | Path, data: bytes, what: str | None = None) -> Path:
    """Write `data` to `path` atomically (inside a transaction: at its commit). `what` names the
    output (an option such as --stats) in the error when two outputs go to one path."""
    from .errors import OutputError

    path = Path(path)
    kind = _not_regular(path)
    if kind and not path.is_dir():
        raise OutputError(f"{path}: expected a regular file to write (it is {kind}: ringc never replaces one; "
                          "give another path)")
    make_dir(path.parent)
    tmp, handed_over = None, False
    try:
        with held():                # a Ctrl-C between mkstemp and `tmp = ...` would leave the file behind
            fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
            tmp = Path(name)
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp, 0o666 & ~_UMASK)
        if _active is not None:
            _active.stage(tmp, path, what)      # from here the transaction's rollback removes it
        else:
            os.replace(tmp, path)
        handed_over = True
    except BaseException:
        if tmp is not None and not handed_over:
            tmp.unlink(missing_ok=True)
        raise
    return path


def remove_output(path: str | Path) -> None:
    """Delete an earlier output that this command's results make stale (at commit, inside a transaction)."""
    path = Path(path)
    if _active is not None:
        _active.removals.append(path)
    else:
        path.unlink(missing_ok=True)


def write_text(path: str | Path, text: str, what: str | None = None) -> Path:
    return write_bytes(path, text.encode("utf-8"), what)


def strict_json_value(value):
    """NaN and inf become null: JSON has no such numbers, and other tools' parsers reject them."""
    if isinstance(value, float):
        return value if np.isfinite(value) else None
    if isinstance(value, np.generic):
        return strict_json_value(value.item())
    if isinstance(value, dict):
        return {k: strict_json_value(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [strict_json_value(v) for v in value]
    return value


def write_json(path: str | Path, data, what: str | None = None) -> Path:
    return write_text(path, json.dumps(strict_json_value(data), indent=2, allow_nan=False) + "\n", what)


def write_npz(path: str | Path, **arrays: np.ndarray) -> Path:
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    return write_bytes(path, buffer.getvalue())


def line_of_item(text: str, separators: bytes, limit: int) -> int | None:
    """The 1-based line where `text` holds its (limit + 1)-th separator, or None within the limit:
    a bound on values (commas, newlines) counted in milliseconds, before a slow parser sees them."""
    import numpy as np

    data = np.frombuffer(text.encode("utf-8", "surrogatepass"), dtype=np.uint8)
    is_separator = np.isin(data, np.frombuffer(separators, dtype=np.uint8))
    positions = np.flatnonzero(is_separator)
    if len(positions) <= limit:
        return None
    return int(np.count_nonzero(data[:positions[limit]] == ord("\n"))) + 1

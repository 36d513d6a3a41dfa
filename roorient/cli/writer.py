"""The one writer of every file roorient writes: records, summaries, tables, pictures.

``Output(path)`` is a context manager giving a stream (text, or bytes with
``binary=True``).  What happens depends on what the path is:

* a regular file, or a path that does not exist yet: a temporary file in the
  target's folder, ``os.replace``d over the target when the command succeeds
  and removed otherwise.  An existing target keeps its permissions and owner;
  a new one gets 0666 less the umask.  When the final ``os.replace`` fails (a
  bind-mounted single file) the finished output is copied into the target in
  place;
* a symbolic link: the file it points to is replaced in that file's folder as
  above, and the link stays a link; a dangling link is created at its target;
* anything else (FIFO, character or block device, socket, ``/dev/stdout``,
  ``/proc/self/fd/N``): opened and written as a stream, like stdout, without a
  temporary file and without ever replacing the path.  Atomicity does not
  apply to such a target;
* ``None`` or ``-``: stdout.

An error while writing (a full disk, a closed pipe, EIO) is one line naming the
target and exit code 2 (``WriteError``); a reader of stdout that goes away
(``| head``) raises ``StdoutClosed``, which the CLI ends quietly.

The failure rule, the same for every command (docs/output.md): a replaceable
target is replaced only when the command exits 0.  A command that will exit 1
calls ``partial(reason)`` when part of it succeeded (the output then goes to
``TARGET.partial`` beside the file) or ``keep(reason)`` when nothing did
(nothing is written); the old target stays and stderr says so.  An exception,
Ctrl-C, SIGTERM or SIGHUP also keeps it and removes the temporary file.

``roorient.cli.same_file.check_output`` refuses an output that is one of the
inputs before anything is read.
"""

from __future__ import annotations

import errno
import io
import os
import stat
import sys
from collections.abc import Iterable
from pathlib import Path
from types import TracebackType
from typing import IO, Any, cast

from roorient.cli.descriptors import connect, fdopen, self_fd, write_all
from roorient.cli.same_file import check_output
from roorient.errors import RoorientError

#: errno values that mean "this folder does not let us create a file"
_NOT_WRITABLE = {errno.EACCES, errno.EPERM, errno.EROFS}

class WriteError(RoorientError):
    """An output cannot be written (exit code 2)."""

    exit_code = 2


class StdoutClosed(Exception):
    """The reader of stdout went away (``| head``): not an error of roorient's.

    Deliberately not an ``OSError``: click turns an EPIPE ``OSError`` into exit 1.
    """


def _message(exc: OSError) -> str:
    return exc.strerror or str(exc)


class _Guarded:
    """A stream whose write errors become one line naming the target (exit 2)."""

    def __init__(self, raw: Any, label: str, note: str = "", stdout: bool = False) -> None:
        self._raw = raw
        self._label = label
        self._note = note
        self._stdout = stdout

    def _fail(self, exc: OSError) -> Exception:
        if self._stdout and exc.errno == errno.EPIPE:
            return StdoutClosed()
        return WriteError(f"cannot write: {_message(exc)}{self._note}", source=self._label)

    def write(self, data: Any) -> int:
        try:
            return cast(int, self._raw.write(data))
        except OSError as exc:
            raise self._fail(exc) from None

    def writelines(self, lines: Iterable[Any]) -> None:
        for line in lines:
            self.write(line)

    def write_text_bytes(self, text: str) -> None:
        """``text`` as UTF-8 straight to the bytes under a text file (the text layer is
        flushed first, so the order is kept); through ``write`` for any other stream."""
        if not isinstance(self._raw, io.TextIOWrapper):
            self.write(text)
            return
        try:
            self._raw.flush()
            self._raw.buffer.write(text.encode("utf-8"))
        except OSError as exc:
            raise self._fail(exc) from None

    def flush(self) -> None:
        try:
            self._raw.flush()
        except OSError as exc:
            raise self._fail(exc) from None

    def close(self) -> None:
        """Closing is the writer's business (at the end of the ``with``)."""

    def __getattr__(self, name: str) -> Any:
        return getattr(self._raw, name)


class Output:
    """Context manager giving a stream for stdout, a file (atomic) or a special file.

    ``inputs``: the files the command reads, checked by ``check_output`` here
    (construct the writer before reading them).  ``binary``: a byte stream.
    ``what``: what the path should be, for the message about a directory.
    """

    def __init__(self, path: str | os.PathLike[str] | None, *,
                 inputs: Iterable[str | os.PathLike[str] | None] = (),
                 binary: bool = False, what: str = "a file name for -o/--output") -> None:
        self.path: Path | None = None if path is None or str(path) == "-" else Path(path)
        self.binary = binary
        self.what = what
        self.stream: IO[Any] = sys.stdout
        self._raw: Any = None
        self._tmp: str | None = None
        self._final: str | None = None  # the file replaced (a symlink's target)
        self._existing: os.stat_result | None = None
        self._reason: str | None = None
        self._atomic = False
        self._partial = False
        #: set when nothing succeeded (every model failed): the old target is kept
        self.discard = False
        check_output(self.path, inputs)

    @property
    def atomic(self) -> bool:
        """True when the output goes to a temporary file that replaces the target at the end.

        False for stdout and stream targets (FIFOs, devices): what is written there
        stays written, as on stdout.  Known once the ``with`` has been entered.
        """
        return self._atomic

    def keep(self, reason: str) -> None:
        """Nothing succeeded (exit 1): keep the old target, write nothing, say why."""
        self.discard = True
        self._reason = reason

    def partial(self, reason: str) -> None:
        """Part failed (exit 1): keep the old target, the output goes to TARGET.partial."""
        self._partial = True
        self._reason = reason

    # ------------------------------------------------------------------ open

    def __enter__(self) -> IO[Any]:
        if self.path is None:
            if sys.stdout is None:
                raise WriteError("stdout is closed; expected -o FILE, or an open stdout")
            raw = sys.stdout.buffer if self.binary else sys.stdout
            self.stream = cast(IO[Any], _Guarded(raw, "stdout", stdout=True))
            return self.stream
        name = str(self.path)
        fd, in_proc = self_fd(name)
        if fd is not None:
            try:
                self._open_stream(os.dup(fd))
            except OSError as exc:
                raise WriteError(f"cannot write: {_message(exc)}", source=name) from None
            return self.stream
        try:
            st: os.stat_result | None = os.stat(name)
        except FileNotFoundError:
            st = None  # a new file, or a dangling link: created where it points
        except OSError as exc:
            raise WriteError(f"cannot write: {_message(exc)}", source=name) from None
        if st is not None and stat.S_ISDIR(st.st_mode):
            raise WriteError(f"is a directory; expected {self.what}", source=name)
        if st is not None and (in_proc or not stat.S_ISREG(st.st_mode)):
            flags = os.O_WRONLY | getattr(os, "O_CLOEXEC", 0)
            if stat.S_ISREG(st.st_mode):
                flags |= os.O_APPEND  # never truncate what a stream target holds
            try:
                if stat.S_ISSOCK(st.st_mode):
                    self._open_stream(connect(name))
                else:
                    self._open_stream(os.open(name, flags))
            except OSError as exc:
                raise WriteError(f"cannot open: {_message(exc)}", source=name) from None
            return self.stream
        self._existing = st
        self._final = os.path.realpath(name)
        self._open_temporary()
        return self.stream

    def _open_stream(self, fd: int) -> None:
        self._raw = fdopen(fd, self.binary)
        self.stream = cast(IO[Any], _Guarded(self._raw, str(self.path)))

    def _open_temporary(self) -> None:
        import tempfile  # only needed for -o: kept off the start-up path

        assert self._final is not None
        final = Path(self._final)
        folder = final.parent
        if not folder.is_dir():
            raise WriteError(f"cannot write: the folder {str(folder)!r} does not exist; "
                             "expected an existing folder", source=str(self.path))
        # Ctrl-C, SIGTERM and SIGHUP raise where the program is (main._terminate): one
        # arriving between the temporary's creation and the end of __enter__ would leave
        # it behind (``with`` calls no __exit__ then).  So they wait while it is made and
        # named, and anything raised after that removes it.
        import signal

        mask = {getattr(signal, n) for n in ("SIGINT", "SIGTERM", "SIGHUP")
                if hasattr(signal, n)}
        block = getattr(signal, "pthread_sigmask", None)
        fd: int | None = None
        try:
            old = block(signal.SIG_BLOCK, mask) if block else None
            try:
                fd, self._tmp = tempfile.mkstemp(dir=folder, prefix=f".{final.name[:200]}.",
                                                 suffix=".tmp")
            finally:
                if block and old is not None:
                    block(signal.SIG_SETMASK, old)
            self._raw = fdopen(fd, self.binary)
            fd = None  # the stream owns it now
            self._atomic = True
            note = "; the old file is left as it was" if self._existing is not None else ""
            self.stream = cast(IO[Any], _Guarded(self._raw, str(self.path), note))
        except BaseException as exc:
            made = self._tmp is not None
            if fd is not None:
                os.close(fd)
            elif self._raw is not None:
                self._raw.close()
                self._raw = None
            self._remove_temporary()
            if isinstance(exc, OSError) and not made:
                hint = "; expected a writable folder" if exc.errno in _NOT_WRITABLE else ""
                raise WriteError(f"cannot write: {_message(exc)}{hint}",
                                 source=str(self.path)) from None
            raise

    # ----------------------------------------------------------------- close

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        ok = exc_type is None or (
            exc_type is SystemExit and getattr(exc, "code", 1) in (0, 1, None))
        if self.path is None:
            if ok:
                self.stream.flush()
            else:
                try:
                    self.stream.flush()
                except Exception:
                    pass  # the exception in flight says more
            return
        if self._tmp is None:  # a stream target
            self._close(ok)
            return
        try:
            closed = self._close(ok)
            if not (ok and closed):
                return
            if self.discard or self._partial:
                old = "left unchanged" if self._existing is not None else "not written"
                where = ""
                if self._partial and not self.discard:
                    assert self._final is not None
                    self._final += ".partial"
                    self._existing = _stat(self._final)
                    self._commit()
                    link = os.path.islink(str(self.path))  # else named as the user did
                    where = f"; the output is in {self._final if link else f'{self.path}.partial'}"
                click_error(f"{self._reason or 'nothing succeeded'}; {self.path} {old}{where}")
                return
            self._commit()
        finally:
            self._remove_temporary()

    def _close(self, ok: bool) -> bool:
        """Close the stream; False when it failed while an exception is in flight."""
        try:
            self._raw.close()
        except OSError as exc:
            if not ok:
                return False  # the exception in flight says more
            note = ("; the old file is left as it was"
                    if self._tmp is not None and self._existing is not None else "")
            raise WriteError(f"cannot write: {_message(exc)}{note}",
                             source=str(self.path)) from None
        return True

    def _commit(self) -> None:
        assert self._tmp is not None and self._final is not None
        old = self._existing
        try:
            if old is not None:
                os.chmod(self._tmp, stat.S_IMODE(old.st_mode))
                if hasattr(os, "chown"):
                    try:
                        os.chown(self._tmp, old.st_uid, old.st_gid)
                    except OSError:
                        pass  # only root may give a file away; keep ours
            else:
                umask = os.umask(0)
                os.umask(umask)
                os.chmod(self._tmp, 0o666 & ~umask)
        except OSError:
            pass
        try:
            os.replace(self._tmp, self._final)
        except OSError as exc:
            self._in_place(exc)

    def _in_place(self, failed: OSError) -> None:
        """``os.replace`` failed (a bind-mounted single file): write the target in place."""
        assert self._tmp is not None and self._final is not None
        try:
            fd = os.open(self._final, os.O_WRONLY | os.O_CREAT | getattr(os, "O_CLOEXEC", 0),
                         0o666)
        except OSError as exc:
            raise WriteError(f"cannot replace the file ({_message(failed)}) nor open it "
                             f"({_message(exc)}); it is left as it was",
                             source=str(self.path)) from None
        written = False
        try:
            with open(self._tmp, "rb") as src:
                while True:
                    block = src.read(1 << 20)
                    if not block:
                        break
                    written = True
                    write_all(fd, block)
            os.ftruncate(fd, os.lseek(fd, 0, os.SEEK_CUR))
        except OSError as exc:
            state = "it may be incomplete" if written else "it is left as it was"
            raise WriteError(f"cannot replace the file ({_message(failed)}) nor write it in "
                             f"place ({_message(exc)}); {state}", source=str(self.path)) from None
        finally:
            os.close(fd)

    def _remove_temporary(self) -> None:
        if self._tmp is not None:
            try:
                os.unlink(self._tmp)
            except OSError:
                pass
            self._tmp = None


def _stat(path: str) -> os.stat_result | None:
    """The stat of an existing regular file, else None (a new file)."""
    try:
        st = os.stat(path)
    except OSError:
        return None
    return st if stat.S_ISREG(st.st_mode) else None


def write_text(stream: IO[Any], text: str) -> None:
    """A big block of text to a stream of ``Output``, as bytes where it can."""
    if isinstance(stream, _Guarded):
        stream.write_text_bytes(text)
    else:
        stream.write(text)


def click_error(message: str) -> None:
    """One line on stderr (``roorient.cli.main.error``, without importing the group)."""
    import click

    click.echo(f"roorient: error: {message}", err=True)

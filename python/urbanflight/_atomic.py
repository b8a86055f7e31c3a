"""Atomic outputs: every file of a run is written under a temporary name in the
output directory and renamed into place, the summary last, so a directory either
holds a consistent result or says it failed (docs/limits.md, "Files and CLI").

Two tools, for every writer of the package (mission outputs, plan, demo, Monte
Carlo, and any new format):

- ``atomic_write(path)``: one file; a context manager yielding the open file of a
  temporary sibling (``.<name>.<pid>.tmp``), renamed onto ``path`` when the block
  ends without an error, removed otherwise.
- ``OutputDir(out_dir, command)``: a whole result. ``d.path(name)`` gives where a
  writer puts file ``name`` (a staging folder ``.urbanflight-partial-<pid>/`` inside
  out_dir, so the rename is on the same file system); ``d.commit()`` renames every
  staged file into out_dir (the summary last), removes the files a previous run of
  ours left that this one did not write, and records the list in ``manifest.json``,
  the marker that says the folder is ours. An existing non-empty folder without
  that marker (the user's files) is refused unless ``overwrite=True``.

A failed write raises ``OutputError`` (an OSError) naming the file and the cause;
the staged files are removed and the previous summary is gone, so no stale summary
sits beside a half-written result. Not thread-safe: one OutputDir per run.
"""

from __future__ import annotations

import contextlib
import errno
import fnmatch
import json
import os
import shutil
from collections.abc import Iterator

from ._core import InvalidInputError

__all__ = [
    "MANIFEST",
    "MAX_OUTPUT_BYTES",
    "OutputDir",
    "OutputError",
    "atomic_write",
    "check_out_dir",
    "read_manifest",
    "write_manifest",
]

MANIFEST = "manifest.json"
# The largest single output file a command writes (bytes); a larger one is refused
# before it is written (docs/limits.md).
MAX_OUTPUT_BYTES = 512 * 1024 * 1024


class OutputError(OSError):
    """Writing an output file failed (full disk, read-only file system, ...): names the file."""

    def __init__(self, path, cause: BaseException | str):
        err = getattr(cause, "errno", None)
        super().__init__(err if err is not None else errno.EIO, str(cause))
        self.path = os.fspath(path)
        self.cause = cause

    def __str__(self) -> str:
        c = self.cause
        why = c.strerror if isinstance(c, OSError) and c.strerror else str(c)
        return f"writing {self.path}: {why}"


def _tmp_name(path: str) -> str:
    d, base = os.path.split(path)
    stem, ext = os.path.splitext(base)
    # Keep the extension: np.savez and savefig pick the format from it.
    return os.path.join(d, f".{stem}.{os.getpid()}.tmp{ext}")


def _fsync_dir(d: str) -> None:
    try:
        fd = os.open(d or ".", os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_write(
    path, mode: str = "w", encoding: str | None = "utf-8", newline: str | None = None
) -> Iterator:
    """Open a temporary sibling of ``path`` for writing; rename it onto ``path`` at the end
    of the block (after flush + fsync), or remove it if the block raises. A failure of
    the file system raises OutputError naming ``path``."""
    path = os.fspath(path)
    tmp = _tmp_name(path)
    kw = {} if "b" in mode else {"encoding": encoding, "newline": newline}
    try:
        fh = open(tmp, mode, **kw)  # noqa: SIM115 - closed below, after the flush and fsync
    except OSError as exc:
        raise OutputError(path, exc) from None
    try:
        with fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        _unlink(tmp)
        if isinstance(exc, OutputError):
            raise
        raise OutputError(path, exc) from None
    except BaseException:
        _unlink(tmp)
        raise


def _unlink(p: str) -> None:
    with contextlib.suppress(OSError):
        os.unlink(p)


def read_manifest(out_dir) -> dict | None:
    """The manifest of a previous urbanflight run in out_dir, or None (absent, unreadable,
    not ours)."""
    p = os.path.join(os.fspath(out_dir), MANIFEST)
    try:
        if not os.path.isfile(p) or os.path.getsize(p) > 1 << 20:
            return None
        with open(p, encoding="utf-8") as fh:
            m = json.load(fh)
    except (OSError, ValueError, RecursionError):
        return None
    if not isinstance(m, dict) or m.get("tool") != "urbanflight" or not isinstance(m.get("files", []), list):
        return None
    return m


def write_manifest(
    out_dir, command: str, status: str, files, summary: str = "summary.json", error: str | None = None
) -> None:
    """out_dir/manifest.json: the marker of a folder written by urbanflight `command`, its
    status (writing | complete | failed | running | interrupted) and the files it wrote."""
    from . import __version__

    m = {
        "tool": "urbanflight",
        "version": __version__,
        "command": command,
        "status": status,
        "summary": summary,
        "files": list(files),
    }
    if error:
        m["error"] = error
    with atomic_write(os.path.join(os.fspath(out_dir), MANIFEST)) as fh:
        json.dump(m, fh, indent=1)
        fh.write("\n")


# The files each command wrote before manifest.json existed: a folder holding nothing else
# is a previous run of ours (written by an older urbanflight) and is replaced without --overwrite.
_LEGACY_OUTPUTS = {
    "fly": (
        "summary.json",
        "scenario.toml",
        "log.npz",
        "log.csv",
        "route.csv",
        "plans.json",
        "power.csv",
        "setpoints_ned.csv",
        "flight.mcap",
        "flight.html",
        "fig[0-9][0-9]_*.png",
        "fig[0-9][0-9]_*.svg",
        "fig[0-9][0-9]_*.pdf",
    ),
    "demo": ("summary.json", "drift.png", "log.npz"),
    "plan": (
        "trajectory.csv",
        "trajectory.json",
        "planned.plan",
        "trajectory.png",
        "trajectory.svg",
        "trajectory.pdf",
    ),
    "rotor-failures": ("rotor_failures.json", "rotor_failures.md"),
}


def _legacy_ours(entries, command: str) -> bool:

    pats = _LEGACY_OUTPUTS.get(command, ())
    return bool(entries) and all(any(fnmatch.fnmatchcase(e, p) for p in pats) for e in entries)


def check_out_dir(out_dir, command: str, overwrite: bool = False, field: str = "out_dir") -> dict | None:
    """Refuse an output folder that cannot hold the result before any work is done:
    a path that is a file, a folder that is not writable, or an existing non-empty
    folder that is not ours (no manifest) or ours from another command, unless
    ``overwrite``. Returns the previous manifest (None if none). InvalidInputError."""
    out = os.fspath(out_dir)
    if os.path.lexists(out) and not os.path.isdir(out):
        msg = f"{field} = {out!r}: exists and is not a directory"
        raise InvalidInputError(msg)
    prev = None
    if os.path.isdir(out):
        try:
            entries = [e for e in os.listdir(out) if not e.startswith(".urbanflight-partial-")]
        except OSError as exc:
            msg = f"{field} = {out!r}: cannot be listed ({exc.strerror})"
            raise InvalidInputError(msg) from None
        prev = read_manifest(out)
        if entries and not overwrite:
            if prev is None and _legacy_ours(entries, command):
                return {"tool": "urbanflight", "command": command, "files": sorted(entries)}
            if prev is None:
                msg = (
                    f"{field} = {out!r}: not empty and not the output of an urbanflight run (no {MANIFEST}); "
                    "pass --overwrite (overwrite=True) to write into it anyway"
                )
                raise InvalidInputError(msg)
            if prev.get("command") != command:
                msg = (
                    f"{field} = {out!r}: holds the output of 'urbanflight {prev.get('command')}', not '{command}'; "
                    "pass --overwrite (overwrite=True) to replace it"
                )
                raise InvalidInputError(msg)
    parent = out
    while parent and not os.path.isdir(parent):
        parent = os.path.dirname(parent)
    parent = parent or "."
    if not os.access(parent, os.W_OK | os.X_OK):
        msg = f"{field} = {out!r}: {parent!r} is not writable"
        raise InvalidInputError(msg)
    return prev


class OutputDir:
    """One run's outputs in ``out_dir`` (module docstring). Not thread-safe."""

    def __init__(
        self,
        out_dir,
        command: str,
        overwrite: bool = False,
        summary: str = "summary.json",
        field: str = "out_dir",
    ):
        self.out_dir = os.fspath(out_dir)
        self.command = command
        self.summary = summary
        self._prev = check_out_dir(self.out_dir, command, overwrite, field)
        try:
            os.makedirs(self.out_dir, exist_ok=True)
        except OSError as exc:
            raise OutputError(self.out_dir, exc) from None
        self.stage = os.path.join(self.out_dir, f".urbanflight-partial-{os.getpid()}")
        shutil.rmtree(self.stage, ignore_errors=True)
        try:
            # The previous summary goes first: from here on, until commit, the folder says
            # "no consistent result" (no summary), whatever happens.
            _remove(os.path.join(self.out_dir, summary))
            os.makedirs(self.stage)
            self._write_manifest("writing", sorted(self._prev_files()))
        except OSError as exc:
            shutil.rmtree(self.stage, ignore_errors=True)
            raise OutputError(getattr(exc, "filename", None) or self.out_dir, exc) from None
        self.names: list = []
        self._current = None

    def _prev_files(self) -> list:
        if not self._prev:
            return []
        return [f for f in self._prev.get("files", []) if isinstance(f, str) and _plain_name(f)]

    def path(self, name: str) -> str:
        """Where to write output ``name`` (a relative path, e.g. 'log.npz' or 'figures/a.png')."""
        if not _plain_name(name) or name == MANIFEST:
            msg = f"output name {name!r}: must be a relative path inside the output folder"
            raise ValueError(msg)
        p = os.path.join(self.stage, name)
        os.makedirs(os.path.dirname(p), exist_ok=True)
        if name not in self.names:
            self.names.append(name)
        self._current = name
        return p

    @contextlib.contextmanager
    def writing(self, name: str) -> Iterator[str]:
        """``with d.writing('log.npz') as p: np.savez(p, ...)``: an OSError inside becomes an
        OutputError naming the final file."""
        p = self.path(name)
        with self.guard(name):
            yield p

    @contextlib.contextmanager
    def guard(self, name: str) -> Iterator[None]:
        """An OSError inside becomes an OutputError naming out_dir/name (a writer that puts
        several files into ``d.stage`` itself, then ``d.adopt``s them)."""
        try:
            yield
        except OSError as exc:
            cause = exc.cause if isinstance(exc, OutputError) else exc
            where = (
                exc.path
                if isinstance(exc, OutputError)
                else os.fspath(getattr(exc, "filename", None) or os.path.join(self.stage, name))
            )
            if os.path.commonpath([os.path.abspath(where), os.path.abspath(self.stage)]) == os.path.abspath(
                self.stage
            ):
                where = os.path.join(self.out_dir, name)  # the final name, not the staged or temporary one
            raise OutputError(where, cause) from None

    @contextlib.contextmanager
    def open(self, name: str, mode: str = "w", encoding: str | None = "utf-8", newline: str | None = None):
        kw = {} if "b" in mode else {"encoding": encoding, "newline": newline}
        with self.writing(name) as p, open(p, mode, **kw) as fh:
            yield fh

    def adopt(self, written) -> None:
        """Register files a writer put into the staging folder itself (e.g. a figures helper
        given ``d.stage`` as its folder): absolute paths or names relative to it."""
        for p in written:
            rel = os.path.relpath(os.fspath(p), self.stage)
            if _plain_name(rel) and rel not in self.names:
                self.names.append(rel)

    def final(self, name: str) -> str:
        return os.path.join(self.out_dir, name)

    def commit(self) -> dict:
        """Rename every staged file into place (summary last), remove what a previous run of
        ours left and this one did not write, and write the manifest; returns {name: path}."""
        try:
            for name in self.names:
                if not os.path.isfile(os.path.join(self.stage, name)):
                    raise OutputError(self.final(name), "the writer did not produce it")
            for name in self.names:
                if name != self.summary:
                    self._move(name)
            for old in self._prev_files():
                if old not in self.names and old != self.summary:
                    _remove(self.final(old))
            self._write_manifest("complete", self.names)
            if self.summary in self.names:
                self._move(self.summary)
            _fsync_dir(self.out_dir)
        except OSError as exc:
            self.abort(exc)
            if isinstance(exc, OutputError):
                raise
            raise OutputError(getattr(exc, "filename", None) or self.out_dir, exc) from None
        shutil.rmtree(self.stage, ignore_errors=True)
        return {n: self.final(n) for n in self.names}

    def abort(self, error: BaseException | None = None) -> None:
        """Remove the staged files and, if the disk allows, mark the manifest failed."""
        shutil.rmtree(self.stage, ignore_errors=True)
        _remove(os.path.join(self.out_dir, self.summary))
        try:
            present = [
                f for f in sorted(set(self._prev_files()) | set(self.names)) if os.path.lexists(self.final(f))
            ]  # what a later run of ours may remove
            self._write_manifest("failed", present, error=str(error) if error is not None else None)
        except OSError:
            pass

    def _move(self, name: str) -> None:
        src, dst = os.path.join(self.stage, name), self.final(name)
        try:
            os.makedirs(os.path.dirname(dst), exist_ok=True)
            if os.path.isdir(dst) and not os.path.islink(dst):
                raise IsADirectoryError(errno.EISDIR, "a directory is in the way", dst)
            os.replace(src, dst)
        except OSError as exc:
            raise OutputError(dst, exc) from None

    def _write_manifest(self, status: str, files, error: str | None = None) -> None:
        write_manifest(self.out_dir, self.command, status, files, summary=self.summary, error=error)

    def __enter__(self) -> OutputDir:  # noqa: PYI034 - not subclassed (typing.Self needs 3.11)
        return self

    def __exit__(self, et, ev, tb) -> bool:
        if et is not None:
            self.abort(ev)
        return False


def _plain_name(name: str) -> bool:
    n = os.path.normpath(name)
    return bool(n) and not os.path.isabs(n) and n != "." and not n.startswith("..")


def _remove(p: str) -> None:
    try:
        if os.path.islink(p) or os.path.isfile(p):
            os.unlink(p)
    except FileNotFoundError:
        pass

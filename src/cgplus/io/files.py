"""Reading and writing documents: JSON (or YAML), size limit, atomic writes.

Every failure to read a document is an :class:`~cgplus.errors.InputError`
naming the file, with the JSON path ``$`` (the whole document) or
``$.format``, as formats.md asks of bad input. Writes go to a temporary file
in the target's directory that is then renamed into place, so a crash never
leaves a half-written scene or plan behind.
"""

from __future__ import annotations

import contextlib
import errno
import json
import math
import os
import re
import stat
from json.encoder import encode_basestring_ascii as _quote
from pathlib import Path
from typing import Any

import msgspec
import numpy as np

from ..errors import InputError

MAX_FILE_BYTES = 50 * 1024 * 1024
"""Documents larger than this (50 MB) are refused before they are parsed."""

YAML_SUFFIXES = (".yaml", ".yml")


def _no_duplicate_keys(pairs: list[tuple[str, Any]]) -> dict:
    out = dict(pairs)
    if len(out) != len(pairs):  # the rare case: name the first key given twice
        seen: set = set()
        for key, _ in pairs:
            if key in seen:
                raise ValueError(f"duplicate key {key!r} in a JSON object")
            seen.add(key)
    return out


def _yaml_loader():
    """PyYAML's safe loader with YAML 1.2 booleans: ``on``, ``yes``, ``no`` stay strings.

    YAML 1.1 reads the key ``on`` (a goal relation) as ``True``; only
    ``true`` / ``false`` are booleans here.
    """
    import yaml

    class Loader(yaml.SafeLoader):
        pass

    bool_tag = "tag:yaml.org,2002:bool"
    Loader.yaml_implicit_resolvers = {
        first: [(tag, rx) for tag, rx in resolvers if tag != bool_tag]
        for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
    }
    Loader.add_implicit_resolver(bool_tag, re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF"))
    return Loader


def parse_text(text: str, file: str | None = None, yaml: bool = False) -> Any:
    """Parse JSON (or YAML) ``text``; syntax errors name the line and column.

    Python's JSON reader accepts ``NaN`` and ``Infinity``; they are kept here
    and refused by the models with the field's path.
    """
    if yaml:
        import yaml as pyyaml

        try:
            return pyyaml.load(text, Loader=_yaml_loader())
        except pyyaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            where = f" at line {mark.line + 1} column {mark.column + 1}" if mark is not None else ""
            problem = getattr(exc, "problem", None) or "syntax error"
            raise InputError(f"invalid YAML{where}: {problem}", path="$", file=file) from None
        except RecursionError:
            raise InputError("invalid YAML: nested too deeply", path="$", file=file) from None
    try:
        return json.loads(text, object_pairs_hook=_no_duplicate_keys)
    except json.JSONDecodeError as exc:
        raise InputError(
            f"invalid JSON at line {exc.lineno} column {exc.colno}: {exc.msg}", path="$", file=file
        ) from None
    except ValueError as exc:  # a duplicate key
        raise InputError(str(exc), path="$", file=file) from None
    except RecursionError:
        raise InputError("invalid JSON: nested too deeply", path="$", file=file) from None


def read_document(path: str | os.PathLike, fmt: str | None = None) -> dict:
    """Read the document in file ``path`` and check its ``format``.

    Parameters
    ----------
    path : str or path-like
        A ``.json`` file, or ``.yaml`` / ``.yml`` for YAML of the same structure.
    fmt : str, optional
        The expected ``format`` field, e.g. ``"cgplus-scene/1"``.

    Returns
    -------
    dict
        The parsed document (not yet validated against its model).

    Raises
    ------
    InputError
        Unreadable, too large, not UTF-8, invalid JSON/YAML, not an object, or
        a wrong or missing ``format``.
    """
    file = os.fspath(path)
    p = Path(file)
    try:
        st = p.stat()
    except OSError as exc:
        raise InputError(f"cannot read file: {exc.strerror or exc}", path="$", file=file) from None
    except ValueError as exc:  # a NUL byte in the name
        raise InputError(f"cannot read file: {exc}", path="$", file=file) from None
    size = st.st_size
    if stat.S_ISDIR(st.st_mode):
        raise InputError("is a directory, not a file", path="$", file=file)
    if not stat.S_ISREG(st.st_mode):  # a FIFO or a device would block the read or never end
        raise InputError("is not a regular file (a pipe or a device?)", path="$", file=file)
    if size > MAX_FILE_BYTES:
        raise InputError(
            f"file is {size / 1e6:.1f} MB, larger than the {MAX_FILE_BYTES / 1e6:.0f} MB limit", path="$", file=file
        )
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read file: {exc.strerror or exc}", path="$", file=file) from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(f"not UTF-8 text (byte {exc.start})", path="$", file=file) from None
    doc = parse_text(text, file, yaml=p.suffix.lower() in YAML_SUFFIXES)
    check_format(doc, fmt, file)
    return doc


def check_format(doc: Any, fmt: str | None, file: str | None = None) -> None:
    """Raise :class:`InputError` unless ``doc`` is an object whose ``format`` is ``fmt``."""
    if not isinstance(doc, dict):
        kind = "nothing" if doc is None else type(doc).__name__
        raise InputError(f"must be a JSON object, got {kind}", path="$", file=file)
    if fmt is None:
        return
    if "format" not in doc:
        raise InputError(
            f'missing field "format" (expected {fmt!r}; is this a cgplus file?)', path="$.format", file=file
        )
    if doc["format"] != fmt:
        raise InputError(f"expected format {fmt!r}, got {doc['format']!r}", path="$.format", file=file)


# -- writing ----------------------------------------------------------------------


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (temporary file + ``os.replace``).

    The temporary file lives in the same directory, so the rename never
    crosses file systems; on any failure it is removed and ``path`` is left as
    it was. A new file gets the usual permissions (``0o666`` minus the umask),
    an existing one keeps its own.
    """
    target = Path(os.fspath(path))
    directory = target.parent if str(target.parent) else Path(".")
    # say what is wrong with the path itself, not with the temporary file next to it
    if target.is_dir():
        raise IsADirectoryError(errno.EISDIR, "is a directory; give the path of a file to write", str(target))
    if not directory.is_dir():
        raise FileNotFoundError(errno.ENOENT, f"directory {str(directory)!r} does not exist", str(target))
    try:
        mode = target.stat().st_mode & 0o7777
    except OSError:
        mode = 0o666 & ~_umask()
    # mkstemp's exclusive creation, without importing tempfile (and shutil, random) into every command
    tmp = str(directory / f".{target.name}.{os.getpid()}.{os.urandom(6).hex()}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, mode)
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def atomic_write_text(path: str | os.PathLike, text: str, encoding: str = "utf-8") -> None:
    """Write ``text`` to ``path`` atomically (see :func:`atomic_write_bytes`)."""
    atomic_write_bytes(path, text.encode(encoding))


def jsonable(value: Any) -> Any:
    """``value`` with numpy scalars and arrays turned into plain JSON values.

    Non-finite floats become ``None`` (JSON has no NaN); tuples become lists.
    """
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        x = float(value)
        return x if math.isfinite(x) else None
    if value is None or isinstance(value, str):
        return value
    return str(value)


_CONTAINERS = (list, tuple, dict, np.ndarray)
_BULK = 1000
"""A list of more records than this is written one compact record per line."""


def _is_flat(value: Any) -> bool:
    return isinstance(value, (list, tuple)) and not any(isinstance(v, _CONTAINERS) for v in value)


def _scalar(value: Any) -> str:
    """The JSON text of a number, string, bool or None (anything else through :func:`jsonable`)."""
    t = type(value)
    if t is float:
        return repr(value) if math.isfinite(value) else "null"
    if t is str:
        return _quote(value)
    if t is bool:
        return "true" if value else "false"
    if t is int:
        return repr(value)
    if value is None:
        return "null"
    plain = jsonable(value)
    return _scalar(plain) if type(plain) in (float, str, bool, int) or plain is None else json.dumps(plain)


def _dump(value: Any, indent: int, level: int) -> str:
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, dict):
        if not value:
            return "{}"
        pad = " " * (indent * (level + 1))
        items = [f"{pad}{_quote(str(k))}: {_dump(v, indent, level + 1)}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + " " * (indent * level) + "}"
    if isinstance(value, (list, tuple)):
        if len(value) > _BULK and all(isinstance(v, dict) for v in value):
            # a large scene's objects: one per line, each compact (a 40,000-object goal scene in a plan file
            # is written in a fraction of a second, and stays a file to read line by line)
            pad = " " * (indent * (level + 1))
            items = [pad + msgspec.json.encode(v, enc_hook=jsonable).decode() for v in value]
            return "[\n" + ",\n".join(items) + "\n" + " " * (indent * level) + "]"
        if _is_flat(value) or (len(value) <= 8 and all(_is_flat(v) and len(v) <= 4 for v in value)):
            return (
                "["
                + ", ".join(_dump(v, indent, level) if isinstance(v, _CONTAINERS) else _scalar(v) for v in value)
                + "]"
            )
        pad = " " * (indent * (level + 1))
        items = [f"{pad}{_dump(v, indent, level + 1)}" for v in value]
        return "[\n" + ",\n".join(items) + "\n" + " " * (indent * level) + "]"
    return _scalar(value)


def dumps(doc: Any, indent: int = 2) -> str:
    """``doc`` as JSON text indented by ``indent``, with short number lists on one line.

    >>> print(dumps({"pose": {"xyz": [0, 0, 1]}}), end="")
    {
      "pose": {
        "xyz": [0, 0, 1]
      }
    }
    """
    return _dump(doc, indent, 0) + "\n"


def source(path_or_doc: Any, fmt: str, base_dir=None, file: str | None = None) -> tuple[dict, str | None, Path]:
    """Resolve the ``path_or_doc`` argument of the loaders.

    Returns the document, the file name to put in error messages, and the
    directory that relative paths in the document (mesh files) start from:
    ``base_dir`` if given, else the file's directory, else the working directory.
    """
    if isinstance(path_or_doc, dict):
        check_format(path_or_doc, fmt, file)
        base = Path(base_dir) if base_dir is not None else (Path(file).parent if file else Path.cwd())
        return path_or_doc, file, base
    if not isinstance(path_or_doc, (str, os.PathLike)):
        raise TypeError(f"path_or_doc must be a path or a dict, not {type(path_or_doc).__name__}")
    name = file or os.fspath(path_or_doc)
    try:
        doc = read_document(path_or_doc, fmt)
    except InputError as exc:
        raise InputError(exc.message, exc.path, name) from None
    base = Path(base_dir) if base_dir is not None else Path(os.fspath(path_or_doc)).parent
    return doc, name, base


def write_document(path: str | os.PathLike, doc: dict) -> None:
    """Write ``doc`` atomically as JSON, or as YAML when ``path`` ends in ``.yaml`` / ``.yml``."""
    if Path(os.fspath(path)).suffix.lower() in YAML_SUFFIXES:
        import yaml

        text = yaml.safe_dump(jsonable(doc), sort_keys=False, default_flow_style=None)
    else:
        text = dumps(doc)
    data = text.encode("utf-8")
    if len(data) > MAX_FILE_BYTES:  # every file cgplus writes is one it reads back
        raise InputError(
            f"the document would be {len(data) / 1e6:.1f} MB, larger than the "
            f"{MAX_FILE_BYTES / 1e6:.0f} MB that cgplus reads; nothing was written",
            path="$",
            file=os.fspath(path),
        )
    atomic_write_bytes(path, data)

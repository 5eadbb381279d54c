"""docs/ is the users' contract: it names every command, option, file field and type tag the code has."""

from __future__ import annotations

import argparse
from pathlib import Path

import msgspec
import pytest

from cgplus.cli import build_parser
from cgplus.io import models

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"


def _text(*names: str) -> str:
    return "\n".join((DOCS / n).read_text(encoding="utf-8") for n in names)


def _commands(parser: argparse.ArgumentParser, prefix: str = "") -> dict[str, argparse.ArgumentParser]:
    out = {}
    for a in parser._actions:
        if isinstance(a, argparse._SubParsersAction):
            for name, sub in a.choices.items():
                out[prefix + name] = sub
                out.update(_commands(sub, f"{prefix}{name} "))
    return out


def test_every_command_and_option_is_in_the_cli_page():
    page = _text("cli.md")
    missing = []
    for name, sub in _commands(build_parser()).items():
        top = name.split()[0]
        if f"cgplus {top}" not in page:
            missing.append(f"cgplus {top}")
        if name.startswith("bench ") and f"`{name.split()[1]}`" not in page:
            missing.append(name)
        for a in sub._actions:
            given = [o for o in a.option_strings if o not in ("-h", "--help")]
            if given and not any(f"`{o}" in page or f"{o} " in page for o in given):
                missing.append(f"{name} {given[-1]}")
    assert not missing, f"docs/cli.md does not mention: {sorted(set(missing))}"


def _records():
    for name in dir(models):
        c = getattr(models, name)
        if isinstance(c, type) and issubclass(c, msgspec.Struct) and c.__module__ == models.__name__:
            yield from () if name.startswith("_") else (c,)


def test_every_field_and_type_of_the_files_is_in_the_format_pages():
    pages = _text("formats.md", "motion.md")

    def named(word: str) -> bool:
        return f"`{word}`" in pages or f'"{word}"' in pages

    missing = []
    for rec in _records():
        for f in msgspec.structs.fields(rec):
            if not named(f.encode_name):
                missing.append(f"{rec.__name__}.{f.encode_name}")
        tag = rec.__struct_config__.tag
        if tag is not None and not named(tag):
            missing.append(f"{rec.__name__} type {tag!r}")
    assert not missing, f"docs/formats.md and docs/motion.md do not mention: {missing}"


@pytest.mark.parametrize("path", ["README.md", *[str(p.relative_to(ROOT)) for p in (ROOT / "src").rglob("*.py")]])
def test_users_are_sent_to_docs_not_to_the_shared_spec(path):
    text = (ROOT / path).read_text(encoding="utf-8")
    assert "shared/spec" not in text, path


def test_every_public_name_of_the_package_is_in_the_api_page():
    import cgplus

    page = _text("api.md")
    assert not [n for n in cgplus.__all__ if f"`{n}" not in page]
    assert set(cgplus.__all__) <= set(dir(cgplus))  # dir() shows the lazily loaded names too

"""MkDocs hooks of the docs build.

- docs/_ext is put on sys.path, so that mkdocs-gallery finds the figure scraper
  (``endoforce_scraper``).
- The CLI page is generated: the marker ``<!-- endoforce-cli-help -->`` in docs/cli.md is
  replaced by the ``--help`` text of ``endoforce`` and of each command, as the command itself
  prints it (typer's test runner, 100 columns, no colour). mkdocs-click cannot be used: typer
  >= 0.20 ships its own copy of click, whose options are not ``click.Option`` instances.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
CLI_MARKER = "<!-- endoforce-cli-help -->"
COMMANDS = ("run", "forces", "growth", "invert", "study")
HELP_ENV = {"COLUMNS": "100", "NO_COLOR": "1", "TERM": "dumb", "_TYPER_FORCE_DISABLE_TERMINAL": "1"}


def on_startup(**kwargs: Any) -> None:
    if str(HERE) not in sys.path:
        sys.path.insert(0, str(HERE))


def cli_help(args: list[str]) -> str:
    """What ``endoforce ARGS --help`` prints; raises if the command fails."""
    from typer.testing import CliRunner

    from endoforce.app.cli import app

    result = CliRunner().invoke(app, [*args, "--help"], prog_name="endoforce", env=HELP_ENV)
    if result.exit_code != 0:
        raise RuntimeError(f"endoforce {' '.join(args)} --help exited {result.exit_code}: "
                           f"{result.output}")
    return "\n".join(line.rstrip() for line in result.output.rstrip().splitlines())


def cli_reference() -> str:
    """Markdown: one section per command, each its ``--help`` in a text block."""
    parts = ["## endoforce", "", "```text", cli_help([]), "```", ""]
    for name in COMMANDS:
        parts += [f"## endoforce {name}", "", "```text", cli_help([name]), "```", ""]
    return "\n".join(parts)


def on_page_markdown(markdown: str, page: Any, **kwargs: Any) -> str:
    if CLI_MARKER in markdown:
        return markdown.replace(CLI_MARKER, cli_reference())
    return markdown

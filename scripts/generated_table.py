"""A generated page's table, written between its README's markers so the prose around it stays as written."""

from __future__ import annotations

from pathlib import Path

START, END = "<!-- table:start -->\n", "<!-- table:end -->"


def write_table(readme: Path, table: str) -> None:
    """Put `table` between the markers of `readme` (a new README holds only the markers and the table)."""
    text = readme.read_text() if readme.exists() else f"{START}{END}\n"
    head, _, rest = text.partition(START)
    _, _, tail = rest.partition(END)
    readme.write_text(f"{head}{START}{table}{END}{tail}")

"""A generated page: its summary.json, its figure and its README table, written the same way by every script that
makes one, so the prose around the table stays as written."""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

START, END = "<!-- table:start -->\n", "<!-- table:end -->"


def write_table(readme: Path, table: str) -> None:
    """Put `table` between the markers of `readme` (a new README holds only the markers and the table)."""
    text = readme.read_text() if readme.exists() else f"{START}{END}\n"
    if text.count(START) != 1 or text.count(END) != 1 or text.index(START) > text.index(END):
        raise ValueError(
            f"{readme} needs its table between one {START.strip()} and one later {END} line; put them back "
            "around the generated table (nothing was written)"
        )
    head, _, rest = text.partition(START)
    _, _, tail = rest.partition(END)
    readme.write_text(f"{head}{START}{table}{END}{tail}")


def page_folder(doc: str | None, default: Path) -> Path:
    """The page's folder from the command line (`--out`, default `default`), created if needed."""
    parser = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=default)
    out: Path = parser.parse_args().out
    out.mkdir(parents=True, exist_ok=True)
    return out


def save_figure(fig: Any, path: Path) -> None:
    """Lay out, write at the pages' resolution and release a matplotlib figure."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def write_page(out: Path, summary: dict, table: str, figure: Callable[[Path], None], figure_name: str) -> None:
    """summary.json, the figure (drawn by `figure` into its path) and the README's table."""
    (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    figure(out / figure_name)
    write_table(out / "README.md", table)
    print(f"wrote {out}/summary.json, {figure_name}, README.md")

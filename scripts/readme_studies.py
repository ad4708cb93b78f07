"""Write the README's study summary from the reproduction page's data, so the README never quotes a figure the page
does not hold.

  python -m scripts.readme_studies   # after `make reproduce`; rewrites the block between the README's markers

The block lists each family's measured rows of `docs/reproduction/reproduction.json` (its value, and the paper's
beside it); rows the page marks as not measured are left out. tests/test_quoted_figures.py holds the README to it.
"""

from __future__ import annotations

import json
import re
import textwrap
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "reproduction" / "reproduction.json"
README = ROOT / "README.md"
BEGIN, END = "<!-- studies:begin (scripts/readme_studies.py) -->", "<!-- studies:end -->"
FAMILY_LABELS = {
    "scratch": "From scratch (SAC, the paper's recipe; one policy per layout so far)",
    "seeded": "Demonstration-seeded (cloned from scripts, then SAC with the cloning term; importance from three "
    "full-state seeds per skill)",
}


def _value(row: dict[str, Any]) -> str:
    """A row's figure as the README quotes it: for key states, per seed how many states the 80% rule needs and how
    many of the paper's set they hold; for the other rows their leading value."""
    project = row["project"]
    if row["figure"].startswith("key states"):
        per_seed = re.finditer(r"(\w+): [^;]*\((\d+) states, ([\d.]+%)\)", project)
        rule = {m[1]: f"{m[2]} states ({m[3]})" for m in per_seed}
        found = {m[1]: m[2] for m in re.finditer(r"(\w+): (\d+ of the paper's \d+)", row["difference"])}
        return ", ".join(f"{seed} {rule[seed]} with {found[seed]}" for seed in rule)
    return project.split(" (")[0].split(";")[0]


def studies_block(page: dict[str, Any]) -> str:
    lines = [
        BEGIN,
        "- Studies: `docs/reproduction/index.html` sets each family's figures beside the paper's (`make reproduce`;",
        "  every row follows from the study summaries committed in `docs/reproduction/studies/`). Measured rows:",
    ]
    for family, label in FAMILY_LABELS.items():
        rows = [r for r in page["rows"] if r["family"] == family and not r["project"].startswith("not measured")]
        if rows:
            quoted = "; ".join(f"{r['figure']}: {_value(r)} (paper: {r['paper']})" for r in rows)
            lines += textwrap.wrap(
                f"{label}: {quoted}.", 116, initial_indent="  - ", subsequent_indent="    ", break_on_hyphens=False
            )
    lines.append(END)
    return "\n".join(lines)


def main() -> None:
    text = README.read_text()
    start, end = text.index(BEGIN), text.index(END) + len(END)
    README.write_text(text[:start] + studies_block(json.loads(PAGE.read_text())) + text[end:])
    print(f"readme_studies: {README}")


if __name__ == "__main__":
    main()

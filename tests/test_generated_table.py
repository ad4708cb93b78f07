"""The generated pages' table writer keeps the prose around the table."""

from __future__ import annotations

from scripts.generated_table import write_table


def test_the_table_is_replaced_between_its_markers_and_the_prose_around_it_is_kept(tmp_path):
    readme = tmp_path / "README.md"
    write_table(readme, "| a |\n")
    assert readme.read_text() == "<!-- table:start -->\n| a |\n<!-- table:end -->\n"
    readme.write_text("# Title\n\nBefore.\n\n" + readme.read_text() + "\nAfter.\n")
    write_table(readme, "| b |\n| c |\n")
    expected = "# Title\n\nBefore.\n\n<!-- table:start -->\n| b |\n| c |\n<!-- table:end -->\n\nAfter.\n"
    assert readme.read_text() == expected


def test_a_readme_with_a_lost_marker_is_refused_and_left_as_it_was(tmp_path):
    """With its end marker gone, the writer used to drop everything after the start marker."""
    import pytest

    readme = tmp_path / "README.md"
    for text in ("# T\n<!-- table:start -->\n| a |\nProse.\n", "# T\n| a |\n<!-- table:end -->\nProse.\n", "# T\n"):
        readme.write_text(text)
        with pytest.raises(ValueError, match="put them back"):
            write_table(readme, "| b |\n")
        assert readme.read_text() == text

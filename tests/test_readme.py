"""The README as a reader meets it: every section once, every picture it shows on disk."""

from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def prose() -> str:
    """The README without its code blocks (a `# comment` in a shell example is not a heading)."""
    return re.sub(r"^```.*?^```", "", README.read_text(encoding="utf-8"), flags=re.S | re.M)


def test_every_section_appears_once():
    headings = Counter(line for line in prose().splitlines() if line.startswith("#"))
    assert [h for h, n in headings.items() if n > 1] == []


def test_every_picture_is_in_the_repository():
    pictures = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", prose())
    assert pictures, "the README shows the recordings"
    assert [p for p in pictures if not (README.parent / p).is_file()] == []

"""The README's parameter tables are the schema's (one source of truth)."""
import os
import sys

from helpers import ROOT

sys.path.insert(0, os.path.join(ROOT, 'tools'))

from update_readme import PATTERN, render  # noqa: E402


def test_readme_parameter_tables_match_the_schema():
    with open(os.path.join(ROOT, 'README.md'), encoding='utf-8') as fh:
        text = fh.read()
    groups = {m.group(2) for m in PATTERN.finditer(text)}
    assert groups == {'model', 'wheel', 'spectrum', 'controller'}
    assert render(text) == text, 'README parameter tables are stale: run make readme'


def test_readme_gives_the_two_commands():
    with open(os.path.join(ROOT, 'README.md'), encoding='utf-8') as fh:
        text = fh.read()
    assert 'make run' in text and 'make test' in text

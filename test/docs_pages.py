"""The README and the docs site's pages as the docs tests read them."""
import os
import re

from helpers import ROOT

DOCS = os.path.join(ROOT, 'docs')


def read_page(path: str) -> str:
    """Text of ``path`` (relative to the repository)."""
    with open(os.path.join(ROOT, path), encoding='utf-8') as fh:
        return fh.read()


def pages() -> list[str]:
    """Every Markdown page of the docs site (not under ``_`` folders), repository-relative."""
    out = []
    for base, dirs, files in os.walk(DOCS):
        dirs[:] = [d for d in dirs if not d.startswith('_')]
        out += [os.path.relpath(os.path.join(base, f), ROOT) for f in files if f.endswith('.md')]
    return sorted(out)


def fenced_blocks(path: str) -> list[tuple[str, str]]:
    """(language, body) of every fenced code block of ``path``."""
    return re.findall(r'^```(\w+)\n(.*?)^```', read_page(path), re.S | re.M)

"""The import graph of squeal_ros, read from the source (no module is imported).

Every ``import`` and ``from ... import`` anywhere in a module counts, inside functions
too (an AST walk), relative imports resolved, and so do a package's lazy re-exports
(the module names of its ``_EXPORTS`` dict, :mod:`squeal_ros._lazy`).  An edge goes to
the deepest squeal_ros module named.

``python test/import_graph.py`` rewrites the diagram of ``docs/architecture.md``
(also ``make architecture``); ``test/unit/test_architecture.py`` checks it is current.
"""
from __future__ import annotations

import ast
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
PKG = ROOT / 'squeal_ros'
PAGE = ROOT / 'docs' / 'architecture.md'
#: the lines around the generated diagram in docs/architecture.md (Mermaid text in a
#: ``text`` block: Sphinx needs no extension and no lexer for it), and its first line
BEGIN, END, HEAD = '```text', '```', 'graph TD'


def modules() -> dict[str, pathlib.Path]:
    """Dotted name -> file of every module and package of squeal_ros."""
    out = {}
    for path in sorted(PKG.rglob('*.py')):
        parts = list(path.relative_to(ROOT).with_suffix('').parts)
        if parts[-1] == '__init__':
            parts = parts[:-1]
        out['.'.join(parts)] = path
    return out


def _named(tree: ast.AST, name: str, is_package: bool) -> set[str]:
    """Every module name ``tree`` imports (relative ones resolved), and lazy exports."""
    package = name.split('.') if is_package else name.split('.')[:-1]
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[:len(package) - node.level + 1]
                mod = '.'.join(base + ([node.module] if node.module else []))
            else:
                mod = node.module
            # 'from p import m' needs the module p.m (or, for a name, p itself)
            out.update(f'{mod}.{a.name}' for a in node.names)
        elif (isinstance(node, ast.Assign) and is_package and isinstance(node.value, ast.Dict)
              and any(isinstance(t, ast.Name) and t.id == '_EXPORTS' for t in node.targets)):
            out.update(v.value for v in node.value.values if isinstance(v, ast.Constant))
    return out


def graph() -> dict[str, set[str]]:
    """Module -> the squeal_ros modules it imports (itself excluded)."""
    mods = modules()
    edges = {}
    for name, path in mods.items():
        targets = set()
        for mod in _named(ast.parse(path.read_text()), name, path.name == '__init__.py'):
            while mod and mod not in mods:      # a name inside a module: the module
                mod = mod.rpartition('.')[0]
            if mod and mod != name:
                targets.add(mod)
        edges[name] = targets
    return edges


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one node (Tarjan), sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(limit, 10 * len(edges)))
    try:
        for v in sorted(edges):
            if v not in index:
                visit(v)
    finally:
        sys.setrecursionlimit(limit)
    return sorted(found)


def subpackage(name: str) -> str | None:
    """'squeal_ros.model.disc' -> 'model'; None for the top-level modules."""
    parts = name.split('.')
    return parts[1] if len(parts) > 2 or (len(parts) == 2 and (PKG / parts[1]).is_dir()) \
        else None


def subpackage_edges(edges: dict[str, set[str]]) -> set[tuple[str, str]]:
    """(importer, imported) between different subpackages."""
    out = set()
    for a, targets in edges.items():
        for b in targets:
            sa, sb = subpackage(a), subpackage(b)
            if sa and sb and sa != sb:
                out.add((sa, sb))
    return out


def diagram(edges: dict[str, set[str]] | None = None) -> str:
    """Mermaid text of the subpackages and their imports, without the edges implied by
    others (a -> c is left out when a -> b -> c): the lines between BEGIN and END."""
    pairs = subpackage_edges(graph() if edges is None else edges)
    reach: dict[str, set[str]] = {}
    for a, b in pairs:
        reach.setdefault(a, set()).add(b)

    def reachable(a: str, skip: tuple[str, str]) -> set[str]:
        seen, todo = set(), [b for b in reach.get(a, ()) if (a, b) != skip]
        while todo:
            b = todo.pop()
            if b not in seen:
                seen.add(b)
                todo.extend(reach.get(b, ()))
        return seen

    kept = sorted((a, b) for a, b in pairs if b not in reachable(a, (a, b)))
    return '\n'.join([HEAD] + [f'    {a} --> {b}' for a, b in kept])


def _block(lines: list[str]) -> tuple[int, int, str] | None:
    """(first line, end line, indent) of the page's diagram block, or None."""
    for i, line in enumerate(lines):
        if line.strip() == BEGIN and i + 1 < len(lines) and lines[i + 1].strip() == HEAD:
            indent = line[:len(line) - len(line.lstrip())]
            end = next(j for j in range(i + 1, len(lines)) if lines[j].strip() == END)
            return i + 1, end, indent
    return None


def page_diagram(text: str) -> str | None:
    """The diagram block of the page's text (its indent removed), or None when there is none."""
    lines = text.splitlines()
    found = _block(lines)
    if found is None:
        return None
    start, end, indent = found
    return '\n'.join(line[len(indent):] for line in lines[start:end])


def write_page(path: pathlib.Path = PAGE) -> bool:
    """Put the current diagram into the page; True when it changed."""
    lines = path.read_text().splitlines(keepends=True)
    found = _block([line.rstrip('\n') for line in lines])
    if found is None:
        raise SystemExit(f'{path}: no {BEGIN} block starting {HEAD!r}; allowed: a page '
                         'with one')
    start, end, indent = found
    new = [f'{indent}{line}\n' for line in diagram().splitlines()]
    if lines[start:end] == new:
        return False
    path.write_text(''.join(lines[:start] + new + lines[end:]))
    return True


if __name__ == '__main__':
    print(f"{PAGE.relative_to(ROOT)}: {'updated' if write_page() else 'current'}")

"""No module but the compat module (squeal_ros/nodes/rclpy_compat.py) touches a private
rclpy name."""
# ------------------------------------------------------------ no private rclpy elsewhere
import ast  # noqa: E402
import pathlib  # noqa: E402

import rclpy  # noqa: E402

from helpers import ROOT

PKG = pathlib.Path(ROOT) / 'squeal_ros'


COMPAT = PKG / 'nodes' / 'rclpy_compat.py'


def _private_names(tree) -> set[str]:
    """Single-underscore names a tree assigns on an object (``x._a = ``) or defines."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store):
            out.add(node.attr)
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            out.add(node.name)
    return {n for n in out if n.startswith('_') and not n.startswith('__')}


def _rclpy_private() -> set[str]:
    """rclpy's own private attribute and method names (from its installed sources)."""
    root = pathlib.Path(rclpy.__file__).parent
    names = set()
    for path in root.rglob('*.py'):
        names |= _private_names(ast.parse(path.read_text()))
    return names


def test_no_module_but_the_compat_module_touches_a_private_rclpy_name():
    ours = set()
    trees = {}
    for path in PKG.rglob('*.py'):
        trees[path] = ast.parse(path.read_text())
        ours |= _private_names(trees[path])
    # names squeal_ros defines itself (self._lock, ...) are its own; the rest are rclpy's
    private = _rclpy_private() - ours
    assert {'_parameter_overrides', '_state_machine', '_publishers', '_parameters'} <= private
    bad = []
    for path, tree in trees.items():
        if path == COMPAT:
            continue
        rel = path.relative_to(PKG.parent)
        for node in ast.walk(tree):
            name = None
            if isinstance(node, ast.Attribute) and node.attr in private:
                name = node.attr
            elif isinstance(node, ast.Constant) and node.value in private:
                name = node.value                  # getattr(node, '_parameters', ...)
            elif isinstance(node, (ast.Import, ast.ImportFrom)):
                mods = [a.name for a in node.names] + [getattr(node, 'module', None) or '']
                name = next((m for m in mods if m.startswith(('rclpy.impl', 'rclpy._'))), None)
            if name:
                bad.append(f'{rel}:{node.lineno}: {name}')
    assert not bad, 'private rclpy API outside nodes/rclpy_compat.py: ' + ', '.join(bad)

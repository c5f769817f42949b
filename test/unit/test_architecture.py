"""The package tree is the architecture: imports run one way (nodes -> core)."""
import ast
import pathlib

import pytest

import import_graph
from helpers import ROOT

PKG = pathlib.Path(ROOT) / 'squeal_ros'


#: subpackage -> the squeal_ros subpackages it may import
ALLOWED = {
    'params': {'params'},
    'model': {'params', 'model'},
    'analysis': {'params', 'analysis'},
    'io': {'params', 'model', 'analysis', 'io'},
    # the ROS-free live core of the nodes (pacing, lockstep, held inputs, schedules)
    'live': {'params', 'model', 'analysis', 'live'},
    # the offline run pipeline: drives the model, feeds the analysis and the writers
    'runs': {'params', 'model', 'analysis', 'io', 'runs'},
    'studies': {'params', 'model', 'analysis', 'io', 'runs', 'studies'},
    'nodes': {'params', 'model', 'analysis', 'io', 'live', 'nodes'},
    # the squeal command: one module per command over everything below it
    'cli': {'params', 'model', 'analysis', 'io', 'runs', 'studies', 'live', 'nodes', 'cli'},
}


#: the top-level modules every subpackage may import: leaves (they import no squeal_ros)
LEAVES = {'_lazy', 'thresholds'}


def _imports(path: pathlib.Path) -> set[str]:
    """Absolute names of the modules ``path`` imports (relative ones resolved)."""
    rel = path.relative_to(PKG.parent).with_suffix('')
    parts = list(rel.parts)
    if parts[-1] == '__init__':
        parts = parts[:-1]
    else:
        parts = parts[:-1]          # the module's package
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = parts[:len(parts) - node.level + 1]
                mod = '.'.join(base + ([node.module] if node.module else []))
            else:
                mod = node.module
            out.add(mod)
            out.update(f'{mod}.{a.name}' for a in node.names)
    return out


def _modules():
    return sorted(p for p in PKG.rglob('*.py') if p.parent != PKG or p.name != '__init__.py')


@pytest.mark.parametrize('path', _modules(), ids=lambda p: str(p.relative_to(PKG)))
def test_imports_run_one_way(path):
    rel = path.relative_to(PKG)
    imports = _imports(path)
    if len(rel.parts) == 1:        # top-level modules: the lazy helper, the leaves
        assert not any(m.startswith('rclpy') for m in imports)
        if path.stem in LEAVES:
            assert not any(m.startswith('squeal_ros') for m in imports), rel
        return
    sub = rel.parts[0]
    inner = {m.split('.')[1] for m in imports if m.startswith('squeal_ros.')}
    assert inner <= ALLOWED[sub] | LEAVES, f'{rel} imports {inner - ALLOWED[sub]}'
    assert 'cli' not in inner or sub == 'cli', f'{rel} imports the CLI'
    if sub == 'cli':               # the node commands go through nodes.console only
        assert {m for m in imports if m.startswith('squeal_ros.nodes')} <= {
            'squeal_ros.nodes.console', 'squeal_ros.nodes.console.run_node'}, rel
        assert not any(m.split('.')[0] == 'rclpy' for m in imports), rel
    if sub != 'nodes':
        ros = sorted(m for m in imports if m.split('.')[0] in (
            'rclpy', 'std_msgs', 'rcl_interfaces', 'diagnostic_msgs', 'rosgraph_msgs'))
        assert not ros, f'{rel} (core) imports ROS: {ros}'


def test_no_import_cycle_at_any_level():
    """No cycle among the modules (imports inside functions and lazy exports count), and
    none among the subpackages; every edge between subpackages is one ALLOWED lets."""
    edges = import_graph.graph()
    assert import_graph.cycles(edges) == []
    pairs = import_graph.subpackage_edges(edges)
    upward = sorted((a, b) for a, b in pairs if b not in ALLOWED[a])
    assert upward == [], f'upward imports: {upward}'
    layers = {a: {b for x, b in pairs if x == a} for a in ALLOWED}
    assert import_graph.cycles(layers) == []


def test_import_graph_sees_imports_inside_functions(tmp_path, monkeypatch):
    """The graph counts an import inside a function and a relative one, and the cycle
    finder reports the cycle they close (the shape of the old system -> schemes ->
    stability -> system)."""
    pkg = tmp_path / 'squeal_ros'
    (pkg / 'model').mkdir(parents=True)
    (pkg / '__init__.py').write_text('')
    (pkg / 'model' / '__init__.py').write_text('')
    (pkg / 'model' / 'system.py').write_text('def build():\n    from .schemes import check\n')
    (pkg / 'model' / 'schemes.py').write_text('def check():\n    from . import stability\n')
    (pkg / 'model' / 'stability.py').write_text('from squeal_ros.model.system import build\n')
    (pkg / 'model' / 'disc.py').write_text('import math\n')
    monkeypatch.setattr(import_graph, 'ROOT', tmp_path)
    monkeypatch.setattr(import_graph, 'PKG', pkg)
    edges = import_graph.graph()
    assert edges['squeal_ros.model.system'] == {'squeal_ros.model.schemes'}
    assert edges['squeal_ros.model.schemes'] == {'squeal_ros.model.stability'}
    assert import_graph.cycles(edges) == [['squeal_ros.model.schemes',
                                           'squeal_ros.model.stability',
                                           'squeal_ros.model.system']]


def test_architecture_page_diagram_is_current():
    """docs/architecture.md shows the subpackage diagram generated from the code."""
    page = import_graph.page_diagram(import_graph.PAGE.read_text())
    assert page == import_graph.diagram(), (
        'docs/architecture.md: the diagram is stale; regenerate it with '
        '`make architecture` (python test/import_graph.py)')


def test_no_module_above_budget():
    """No module beyond ~500 lines and no node module beyond ~400 (thin adapters), except
    the cohesive ones listed with a reason."""
    cohesive = {
        # one node class: its outputs, parameter handling and diagnostics (the window
        # bookkeeping, its analysis, parameter checks and diagnostics values, the
        # modal-set client and reporting live in their own modules)
        'nodes/spectrum.py': 460,
        # one LifecycleNode: its parameters, the five transitions and the vehicle file
        # (pacing, inputs, counters and checks live in squeal_ros/live/)
        'nodes/wheel.py': 440,
    }
    for path in _modules():
        rel = str(path.relative_to(PKG))
        n = len(path.read_text().splitlines())
        budget = 420 if rel.startswith('nodes/') else 520
        assert n <= cohesive.get(rel, budget), f'{rel} has {n} lines'


def test_qos_profiles_are_defined_once():
    """Only nodes/qos.py builds a QoSProfile; every node imports its profiles."""
    makers = sorted(str(p.relative_to(PKG)) for p in _modules()
                    if 'QoSProfile(' in p.read_text())
    assert makers == ['nodes/qos.py']


#: the spectrum node's threshold parameters (params/spectrum.py)
THRESHOLD_SPECS = ('detector.min_level', 'detector.on_prominence', 'detector.off_prominence')


def test_detector_thresholds_are_defined_once():
    """No literal default for a level or prominence threshold outside squeal_ros/thresholds.py
    (arguments, dict look-ups and parameter specs take the named constants)."""
    names = ('min_level', 'on_threshold', 'off_threshold', 'prominence_threshold')
    found = []
    for path in _modules():
        if path.name == 'thresholds.py':
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                args = node.args.args + node.args.kwonlyargs
                defaults = [None] * (len(node.args.args) - len(node.args.defaults)) \
                    + list(node.args.defaults) + list(node.args.kw_defaults)
                found += [f'{path.name}:{node.lineno} {a.arg}'
                          for a, d in zip(args, defaults, strict=True)
                          if isinstance(d, ast.Constant) and a.arg.startswith(names)]
            elif isinstance(node, ast.Call) and len(node.args) >= 2 \
                    and isinstance(node.args[0], ast.Constant) \
                    and str(node.args[0].value).startswith(names + THRESHOLD_SPECS) \
                    and any(isinstance(x, ast.Constant) and isinstance(x.value, float)
                            for x in node.args[1:3]):
                found.append(f'{path.name}:{node.lineno} {node.args[0].value}')
    assert found == []

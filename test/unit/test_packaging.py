"""package.xml against the code: the one version string and every run-time dependency.

No ROS install is needed: package.xml is parsed as XML, the imports are read from the
source (AST), the docs' ROS-install commands from README.md and docs/ros-install.md.
"""
import ast
import os
import re
import sys
import xml.etree.ElementTree as ET

import squeal_ros
from squeal_ros._version import package_xml_version

from helpers import ROOT

#: top-level import name -> the key package.xml names it by (where they differ)
KEY_OF_IMPORT = {'numpy': 'python3-numpy', 'scipy': 'python3-scipy', 'yaml': 'python3-yaml',
                 'matplotlib': 'python3-matplotlib', 'h5py': 'python3-h5py',
                 'foxglove': 'foxglove-sdk'}
#: run-time dependencies nothing imports by name, each with what needs it
NOT_IMPORTED = {'llvmlite': 'numba compiles with it',
                'zstandard': 'mcap reads and writes zstd-compressed chunks with it',
                'lz4': 'mcap reads lz4-compressed chunks with it',
                'lifecycle_msgs': "rclpy.lifecycle (the wheel's LifecycleNode) serves them"}
#: rosdep keys of Python packages -> their PyPI names (the pip line may pin one)
PIP_NAME_OF_ROSDEP = {'python3-numpy': 'numpy', 'python3-scipy': 'scipy',
                      'python3-yaml': 'pyyaml', 'python3-matplotlib': 'matplotlib',
                      'python3-h5py': 'h5py'}


def _package():
    return ET.parse(os.path.join(ROOT, 'package.xml')).getroot()


def _exec_depends():
    return [e.text.strip() for e in _package().findall('exec_depend')]


def _pip_keys():
    """The exec_depends rosdep does not know: the block after the 'pip keys' comment."""
    text = open(os.path.join(ROOT, 'package.xml'), encoding='utf-8').read()
    block = text[text.index('<!-- pip keys'):]
    return re.findall(r'<exec_depend>([^<]+)</exec_depend>', block)


def _third_party_imports():
    """Top-level names imported by squeal_ros/ and launch/ that are not stdlib or ours."""
    found = {}
    for top in ('squeal_ros', 'launch'):
        for base, _, files in os.walk(os.path.join(ROOT, top)):
            for name in files:
                if not name.endswith('.py'):
                    continue
                path = os.path.join(base, name)
                with open(path, encoding='utf-8') as f:
                    tree = ast.parse(f.read(), path)
                for node in ast.walk(tree):
                    if isinstance(node, ast.Import):
                        mods = [a.name for a in node.names]
                    elif isinstance(node, ast.ImportFrom) and node.level == 0:
                        mods = [node.module]
                    else:
                        continue
                    for mod in mods:
                        found.setdefault(mod.split('.')[0], os.path.relpath(path, ROOT))
    return {m: p for m, p in found.items()
            if m not in sys.stdlib_module_names and m != 'squeal_ros'}


def _ros_install_commands(path):
    """(pip names, rosdep skip-keys) of a page's ROS-install block."""
    text = open(os.path.join(ROOT, path), encoding='utf-8').read().replace('\\\n', ' ')
    pip = [ln for ln in text.splitlines() if ln.startswith('pip install ')]
    rosdep = [ln for ln in text.splitlines() if 'rosdep install --' in ln]
    assert len(pip) == 1 and len(rosdep) == 1, f'{path}: one pip and one rosdep line'
    names = {n.lower() for n in re.findall(r'([A-Za-z0-9_.-]+)==', pip[0])}
    skip = re.search(r'--skip-keys "([^"]*)"', rosdep[0])
    return names, set(skip.group(1).split()) if skip else set()


def test_one_version_string():
    text = open(os.path.join(ROOT, 'package.xml'), encoding='utf-8').read()
    assert len(re.findall(r'<version>', text)) == 1
    assert re.fullmatch(r'\d+\.\d+\.\d+', package_xml_version())
    assert squeal_ros.__version__ == package_xml_version()
    setup = open(os.path.join(ROOT, 'setup.py'), encoding='utf-8').read()
    init = open(os.path.join(ROOT, 'squeal_ros', '__init__.py'), encoding='utf-8').read()
    for name, src in (('setup.py', setup), ('squeal_ros/__init__.py', init)):
        assert package_xml_version() not in src, f'{name} writes the version again'


def test_changelog_heads_with_this_version():
    text = open(os.path.join(ROOT, 'CHANGELOG.rst'), encoding='utf-8').read()
    lines = text.splitlines()
    assert lines[1] == 'Changelog for package squeal_ros'
    head = [ln for ln in lines if re.fullmatch(r'\d+\.\d+\.\d+ \(\d{4}-\d\d-\d\d\)', ln)]
    assert head and head[0].startswith(package_xml_version() + ' ('), head


def test_every_import_is_a_dependency():
    deps = set(_exec_depends())
    missing = {m: p for m, p in _third_party_imports().items()
               if KEY_OF_IMPORT.get(m, m) not in deps}
    assert not missing, f'imported but not in package.xml: {missing}'


def test_every_dependency_is_imported_or_named_why():
    imported = {KEY_OF_IMPORT.get(m, m) for m in _third_party_imports()}
    extra = set(_exec_depends()) - imported - set(NOT_IMPORTED)
    assert not extra, f'package.xml names {sorted(extra)}, which nothing imports'
    assert set(NOT_IMPORTED) <= set(_exec_depends())


def test_no_test_depends_that_no_test_uses():
    tests = [e.text.strip() for e in _package().findall('test_depend')]
    assert tests == ['python3-pytest']


def test_pip_keys_are_not_rosdep_keys():
    pip = set(_pip_keys())
    assert pip and not pip & set(PIP_NAME_OF_ROSDEP)
    assert not any(k.startswith('python3-') for k in pip), pip


def test_docs_install_what_package_xml_names():
    pip_keys = set(_pip_keys())
    for page in ('README.md', 'docs/ros-install.md'):
        names, skip = _ros_install_commands(page)
        assert skip == pip_keys, (page, sorted(skip ^ pip_keys))
        assert pip_keys <= names, (page, sorted(pip_keys - names))
        rosdep_pinned = names - pip_keys
        assert rosdep_pinned <= set(PIP_NAME_OF_ROSDEP.values()), (page, sorted(rosdep_pinned))
        for name in rosdep_pinned:        # a re-pinned one is still package.xml's dependency
            key = next(k for k, v in PIP_NAME_OF_ROSDEP.items() if v == name)
            assert key in _exec_depends(), (page, name)

"""The README and the docs site, read: a front page (<= 12 KB) with the quick start
commands, a documentation map of existing pages; every shell block tested or marked
illustrative; the parameter reference is the schema's, public names have docstrings,
figures come from ``make figures``, the toctree holds every page."""
import inspect
import os
import re

import squeal_generate
from docs_pages import DOCS, fenced_blocks, pages, read_page
from helpers import ROOT


def test_readme_is_a_front_page():
    text = read_page('README.md')
    assert len(text.encode('utf-8')) <= 12 * 1024
    for heading in ('## Quick start', '## Install', '## At a glance',
                    '## The model in ten lines',
                    '## What the model leaves out', '## Documentation',
                    '## Development and licence'):
        assert heading in text, heading
    # the caveat comes before the quick start, not hundreds of lines down
    assert text.index('**What it cannot:**') < text.index('## Quick start')


def test_readme_documentation_map_names_existing_pages():
    text = read_page('README.md')
    for page in re.findall(r'`(docs/[\w/.*-]+)`', text):
        if page.startswith('docs/_build'):      # make docs' output, not a page
            continue
        if '*' in page:
            assert os.path.isdir(os.path.join(ROOT, os.path.dirname(page))), page
        elif page.endswith('/'):
            assert os.path.isdir(os.path.join(ROOT, page)), page
        else:
            assert os.path.exists(os.path.join(ROOT, page)), page
    row = re.findall(r'^\| `docs/[^|]*\|', text, re.M)
    named = set()
    for cell in row:
        first = None
        for name in re.findall(r'`([^`]+)`', cell):
            if name.startswith('docs/'):
                first = os.path.dirname(name)
                named.add(name)
            else:
                named.add(os.path.join(first, name))
    for page in named:
        if '*' not in page and not page.endswith('/'):
            assert os.path.exists(os.path.join(ROOT, page)), page


def test_readme_gives_the_quick_start_commands():
    text = read_page('README.md')
    assert 'make run' in text and 'make test' in text and 'make docs' in text
    makefile = read_page('Makefile')
    for target in ('run', 'test', 'docs', 'figures'):
        assert re.search(rf'^{target}:', makefile, re.M), target


def test_readme_node_table_names_topics_the_nodes_use():
    """Every topic of the README's node table is a name the node code uses."""
    import glob
    source = ''
    for path in glob.glob(os.path.join(ROOT, 'squeal_ros', 'nodes', '*.py')):
        with open(path, encoding='utf-8') as fh:
            source += fh.read()
    rows = re.findall(r'^\| `(wheel|spectrum|controller|route)` \| (.*) \| (.*) \|$',
                      read_page('README.md'), re.M)
    assert {r[0] for r in rows} == {'wheel', 'spectrum', 'controller', 'route'}
    for node, inputs, outputs in rows:
        for topic in re.findall(r'`([\w/]+)`', inputs + ' ' + outputs):
            assert f"'{topic}'" in source, f'{node}: {topic} is no topic of the nodes'


def test_docs_shell_commands_are_tested_or_illustrative():
    for page in pages() + ['README.md']:
        for lang, body in fenced_blocks(page):
            if lang in ('sh', 'bash', 'shell'):
                quick_start = page == 'README.md' and body.startswith('make run')
                assert quick_start or body.startswith('# illustrative'), \
                    f'{page}: a {lang} block neither tested (console) nor marked illustrative'


def test_pip_lists_pin_the_versions_of_requirements():
    pins = {}
    for name in ('requirements.txt', 'constraints.txt'):
        for line in read_page(name).splitlines():
            m = re.match(r'([A-Za-z0-9_.\[\]-]+)==(\S+)', line)
            if m:
                pins[m.group(1).lower().replace('_', '-')] = m.group(2)
    for path in ('README.md', 'docs/ros-install.md'):
        text = read_page(path).replace('\\\n', ' ')          # backslash continuations
        lines = [ln for ln in text.splitlines() if ln.startswith('pip install ')]
        assert lines, path
        for name, version in re.findall(r'([A-Za-z0-9_.-]+)==(\S+)', lines[0]):
            assert pins.get(name.lower().replace('_', '-')) == version, (path, name)
        for needed in ('numba', 'rosbags', 'mcap', 'foxglove-sdk', 'h5py', 'dask', 'distributed'):
            assert f'{needed}==' in lines[0], (path, needed)


def test_parameter_reference_is_the_schema():
    from squeal_ros.cli.params import schema_markdown
    page = read_page('docs/parameters.md')
    files = squeal_generate.generated_files()
    for group in squeal_generate.PARAM_GROUPS:
        assert f'_generated/params-{group}.md' in page, group
        assert files[f'params-{group}.md'] == schema_markdown(group) + '\n'
        built = os.path.join(DOCS, '_generated', f'params-{group}.md')
        if os.path.exists(built):   # a previous make docs: current, or make docs rewrites it
            squeal_generate.write_generated()
            with open(built, encoding='utf-8') as fh:
                assert fh.read() == files[f'params-{group}.md']
    # one group's table has one row per parameter of that group
    wheel = files['params-wheel.md']
    assert '`block_duration`' in wheel and '`friction.gamma`' not in wheel


def test_public_names_of_the_subpackages_are_documented():
    """The API reference covers each public name, and each has a docstring."""
    import importlib
    missing = []
    for package in squeal_generate.API_PACKAGES:
        mod = importlib.import_module(package)
        names = squeal_generate.public_names(package)
        assert names, package
        rst = squeal_generate.generated_files()[f'api-{package.split(".")[-1]}.rst']
        for name in names:
            obj = getattr(mod, name)
            assert f'{package}.{name}\n' in rst, (package, name)
            if (inspect.isclass(obj) or inspect.isfunction(obj)) and not inspect.getdoc(obj):
                missing.append(f'{package}.{name}')
        page = os.path.join(DOCS, 'api', package.split('.')[-1] + '.md')
        assert os.path.exists(page), page
    assert not missing, f'public names without a docstring: {missing}'


def test_every_figure_in_the_docs_is_made_by_make_figures():
    makefile = read_page('Makefile')
    recipe = re.search(r'^figures:.*?\n((?:\t.*\n)+)', makefile, re.M).group(1)
    shown = set()
    for page in pages() + ['README.md']:
        for target in re.findall(r'!\[[^\]]*\]\(([^)]+\.png)\)', read_page(page)):
            path = os.path.normpath(os.path.join(os.path.dirname(page), target))
            shown.add(path)
            assert os.path.exists(os.path.join(ROOT, path)), path
    assert shown
    for path in shown:
        assert f'--plot {path}' in recipe, f'{path} is not made by make figures'
    for png in os.listdir(DOCS):
        if png.endswith('.png'):
            assert f'--plot docs/{png}' in recipe, png


def test_toctree_holds_every_page_and_the_pages_of_other_work():
    index = read_page('docs/index.md')
    entries = set()
    for block in re.findall(r'```\{toctree\}\n(.*?)```', index, re.S):
        entries |= {ln.strip() for ln in block.splitlines()
                    if ln.strip() and not ln.startswith(':')}
    for stub in ('wheels', 'railway', 'nodes', 'cli', 'install'):
        assert stub in entries, stub
    api = read_page('docs/api/index.md')
    for block in re.findall(r'```\{toctree\}\n(.*?)```', api, re.S):
        entries |= {'api/' + ln.strip() for ln in block.splitlines()
                    if ln.strip() and not ln.startswith(':')}
    names = {p[len('docs/'):-3] for p in pages()} - {'index'}
    assert names == entries, names ^ entries


def test_api_page_example_is_the_tested_readme_example():
    """docs/api/index.md shows the README's Python example, which test_readme runs."""
    readme = re.search(r'\*\*Python API\*\*.*?```python\n(.*?)```', read_page('README.md'), re.S)
    page = re.search(r'```python\n(.*?)```', read_page('docs/api/index.md'), re.S)
    assert readme and page and readme.group(1) == page.group(1)

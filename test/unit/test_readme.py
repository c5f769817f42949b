"""The README's quick start commands and the parameter tables of the docs."""
import os
import re

from helpers import ROOT
from squeal_generate import PARAM_GROUPS, generated_files


def test_readme_parameter_tables_match_the_schema():
    """The parameter reference (docs/parameters.md) is generated from the schema."""
    from squeal_ros.cli.params import schema_markdown
    with open(os.path.join(ROOT, 'docs', 'parameters.md'), encoding='utf-8') as fh:
        text = fh.read()
    groups = set(re.findall(r'_generated/params-(\w+)\.md', text))
    assert groups == {'model', 'wheel', 'spectrum', 'controller', 'route', 'view'}
    assert set(PARAM_GROUPS) == groups
    files = generated_files()
    for g in groups:
        assert files[f'params-{g}.md'] == schema_markdown(g) + '\n', \
            'parameter tables are stale: make docs regenerates them'


def test_readme_gives_the_two_commands():
    with open(os.path.join(ROOT, 'README.md'), encoding='utf-8') as fh:
        text = fh.read()
    assert 'make run' in text and 'make test' in text

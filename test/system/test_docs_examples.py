"""The commands and examples the README and the docs site show, run as a user runs them,
their figures checked: the CLI table, the quick start demo, every ``console`` block,
the Python API and run-file examples."""
import json
import os
import re
import shlex
import subprocess
import sys

import pytest

from squeal_ros.cli import main

from conftest import next_domain_id
from docs_pages import fenced_blocks, pages, read_page
from helpers import ROOT, config

SQUEAL = [sys.executable, '-m', 'squeal_ros.cli']


def _run(command: str, timeout: float = 120) -> str:
    args = shlex.split(command)
    assert args[0] == 'squeal', command
    env = dict(os.environ, ROS_DOMAIN_ID=str(next_domain_id()))
    out = subprocess.run(SQUEAL + args[1:], cwd=ROOT, capture_output=True, text=True,
                         timeout=timeout, env=env)
    assert out.returncode == 0, f'{command}: {out.stderr}'
    return out.stdout + out.stderr


def _cli_table():
    text = read_page('README.md')
    rows = re.findall(r'^\| `(squeal [^`]+)` \|[^|\n]*\| (.*) \|$', text, re.M)
    assert len(rows) >= 5
    return [(cmd, re.findall(r'`([^`]+)`', shows)) for cmd, shows in rows]


@pytest.mark.parametrize('command,figures', _cli_table(), ids=lambda x: str(x)[:40])
def test_readme_cli_table_commands_show_their_figures(command, figures):
    assert figures, command
    out = _run(command)
    for figure in figures:
        assert figure in out, f'{command}: {figure!r} not in its output'


def test_readme_quick_start_demo_shows_its_figures():
    """``make run``'s demo: the levels and the drop quoted in the README's excerpt."""
    text = read_page('README.md')
    excerpt = re.search(r'## Quick start.*?```text\n(.*?)```', text, re.S).group(1)
    quoted = {m.group(1).strip(): (float(m.group(2)), float(m.group(3))) for m in re.finditer(
        r'^  (before|control on|after)\s+[\d.]+-\s*[\d.]+ s:\s+([\d.]+) Hz,\s+([\d.]+) dB$',
        excerpt, re.M)}
    assert set(quoted) == {'before', 'control on', 'after'}
    drop = float(re.search(r'lowered the squeal by ([\d.]+) dB', excerpt).group(1))
    makefile = read_page('Makefile')
    run_args = re.search(r'^run:.*\n\t\$\(VENV\)/bin/squeal (demo [^\n]*)', makefile, re.M).group(1)
    out = _run('squeal ' + run_args.replace('demo', 'demo --json', 1), timeout=240)
    summary = json.loads(out[out.index('{'):out.rindex('}') + 1])
    by = {p['phase']: p for p in summary['phases']}
    for name in ('before', 'after'):   # the squeal: frequency and level as quoted
        assert abs(by[name]['frequency_hz'] - quoted[name][0]) < 1.0, by[name]
        assert abs(by[name]['tone_level_db'] - quoted[name][1]) < 1.0, by[name]
    # with control on the tone is the noise floor: the drop is the figure that matters
    assert by['control on']['tone_level_db'] < quoted['before'][1] - 40.0
    assert abs(summary['level_drop_db'] - drop) < 6.0, summary['level_drop_db']


def _console_blocks():
    out = []
    for page in pages() + ['README.md']:
        for lang, body in fenced_blocks(page):
            if lang == 'console':
                out.append((page, body))
    return out


@pytest.mark.parametrize('page,body', _console_blocks(), ids=lambda x: str(x)[:30])
def test_docs_console_blocks_show_what_the_command_prints(page, body):
    """A ``console`` block: ``$ command`` then the lines it prints, each checked."""
    chunks = re.split(r'^\$ ', body, flags=re.M)[1:]
    assert chunks, page
    for chunk in chunks:
        command, *expected = chunk.rstrip('\n').split('\n')
        out = ' '.join(_run(command).split())
        for line in expected:
            if line.strip() and line.strip() != '...':
                assert ' '.join(line.split()) in out, f'{page}: {command}: {line!r}'




def test_readme_python_api_example_runs():
    """The documented Python API (README, At a glance) runs and finds fig8b's squeal."""
    with open(os.path.join(ROOT, 'README.md'), encoding='utf-8') as fh:
        text = fh.read()
    code = re.search(r'\*\*Python API\*\*.*?```python\n(.*?)```', text, re.S).group(1)
    code = '\n'.join(line[2:] if line.startswith('  ') else line for line in code.splitlines())
    out = subprocess.run([sys.executable, '-c', code], cwd=ROOT, capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert abs(float(out.stdout.split()[-1]) - 6460.0) < 5.0


def test_readme_run_file_example_runs(tmp_path):
    """The example of the run-file page (docs/runfiles.md) runs."""
    import re
    text = open(os.path.join(ROOT, 'docs', 'runfiles.md'), encoding='utf-8').read()
    section = text[text.index('# Run files'):]
    code = re.search(r'```python\n(.*?)```', section, re.S).group(1)
    assert main(['simulate', '--params-file', config('fig8b.yaml'), '--duration', '0.2',
                 '--out', str(tmp_path / 'run.h5')]) == 0
    out = subprocess.run([sys.executable, '-c', code], cwd=tmp_path, capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ['complete', str(round(0.2 / 6e-6)), '0', '15000.0']

"""Pages generated from the code when the docs are built (``make docs``).

* ``_generated/params-GROUP.md``: the parameter table of each group, the text of
  ``squeal params --group GROUP --markdown`` (one schema, one source);
* ``_generated/api-PACKAGE.rst``: one autodoc entry per public name of a subpackage.

The public names of a subpackage are its ``__all__`` or, without one, the classes and
functions its ``__init__`` imports; ``test/unit/test_docs.py`` fails when one of them has no
docstring.
"""
import importlib
import inspect
import os

HERE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(HERE, '_generated')

PARAM_GROUPS = ('model', 'wheel', 'spectrum', 'controller', 'route', 'view')
#: Subpackages whose public names the API reference documents, in page order.
API_PACKAGES = ('squeal_ros.params', 'squeal_ros.model', 'squeal_ros.analysis')
#: Subpackages without public names of their own: their modules are listed instead.
MODULE_PACKAGES = ('squeal_ros.io', 'squeal_ros.studies')


def public_names(package: str) -> list[str]:
    """The public names of a subpackage: ``__all__``, else its imported classes/functions."""
    mod = importlib.import_module(package)
    if hasattr(mod, '__all__'):
        return list(mod.__all__)
    return sorted(n for n, v in vars(mod).items()
                  if not n.startswith('_') and (inspect.isclass(v) or inspect.isfunction(v)))


def _api_rst(package: str) -> str:
    mod = importlib.import_module(package)
    lines = []
    for name in public_names(package):
        obj = getattr(mod, name)
        if inspect.isclass(obj):
            lines += [f'.. autoclass:: {package}.{name}', '   :members:', '']
        elif callable(obj):
            lines += [f'.. autofunction:: {package}.{name}', '']
        else:
            lines += [f'.. autodata:: {package}.{name}', '   :annotation:', '']
    return '\n'.join(lines)


def _modules_rst(package: str) -> str:
    pkg = importlib.import_module(package)
    names = sorted(f[:-3] for f in os.listdir(os.path.dirname(pkg.__file__))
                   if f.endswith('.py') and not f.startswith('_'))
    lines = []
    for name in names:
        lines += [f'.. automodule:: {package}.{name}', '   :no-members:', '']
    return '\n'.join(lines)


def generated_files() -> dict[str, str]:
    """File name under ``_generated/`` -> its text."""
    from squeal_ros.cli.params import schema_markdown
    files = {f'params-{g}.md': schema_markdown(g) + '\n' for g in PARAM_GROUPS}
    for p in API_PACKAGES:
        files[f'api-{p.split(".")[-1]}.rst'] = _api_rst(p)
    for p in MODULE_PACKAGES:
        files[f'modules-{p.split(".")[-1]}.rst'] = _modules_rst(p)
    return files


def write_generated(app=None) -> None:
    """Write the generated files, touching only those whose text changed."""
    os.makedirs(OUT, exist_ok=True)
    for name, text in generated_files().items():
        path = os.path.join(OUT, name)
        if os.path.exists(path):
            with open(path, encoding='utf-8') as fh:
                if fh.read() == text:
                    continue
        with open(path, 'w', encoding='utf-8') as fh:
            fh.write(text)


def setup(app):
    app.connect('builder-inited', write_generated)
    return {'parallel_read_safe': True, 'parallel_write_safe': True}

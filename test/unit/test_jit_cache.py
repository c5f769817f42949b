"""The kernels' numba cache follows the sources compiled into them (model/jit_cache.py)."""
import importlib
import os
import sys
from pathlib import Path

import numba

from squeal_ros.model import kernel, kernel_hold
from squeal_ros.model.jit_cache import source_digest

MAIN = '''
from pathlib import Path
import numba
from squeal_ros.model.jit_cache import njit_cached, source_digest
import {dep} as dep

_njit = njit_cached(source_digest([Path(__file__), Path(__file__).with_name('{dep}.py')]))
f_jit = _njit(dep.f)
f_plain = numba.njit(cache=True)(dep.f)


@_njit
def g(x):
    return 2.0 * f_jit(x)


@numba.njit(cache=True)
def g_plain(x):
    return 2.0 * f_plain(x)
'''


def _import_fresh(tmp_path, main, dep, dep_body):
    path = tmp_path / f'{dep}.py'
    path.write_text(f'def f(x):\n    return {dep_body}\n')
    stamp = os.stat(path).st_mtime + 10 * len(dep_body)   # a later date for each body
    os.utime(path, (stamp, stamp))
    for name in (main, dep):
        sys.modules.pop(name, None)
    importlib.invalidate_caches()
    return importlib.import_module(main)


def test_an_edit_of_a_compiled_callee_alone_compiles_the_caller_anew(tmp_path, monkeypatch):
    main, dep = f'jit_main_{tmp_path.name}', f'jit_dep_{tmp_path.name}'
    (tmp_path / f'{main}.py').write_text(MAIN.format(dep=dep))
    monkeypatch.syspath_prepend(str(tmp_path))
    try:
        first = _import_fresh(tmp_path, main, dep, 'x + 1.0')
        assert first.g(1.0) == first.g_plain(1.0) == 4.0        # compiled, saved to cache
        second = _import_fresh(tmp_path, main, dep, 'x + 2.0')   # same size, later date
        assert second.g(1.0) == 6.0
        # numba's own check reads only the caller's file: the cached caller keeps the old
        # callee (what njit_cached is for)
        assert second.g_plain(1.0) == 4.0
    finally:
        for name in (main, dep):
            sys.modules.pop(name, None)


def test_the_kernel_digest_covers_every_file_its_compiled_functions_come_from():
    here = Path(kernel.__file__).parent
    assert kernel.KERNEL_DIGEST == source_digest(here / n for n in kernel.KERNEL_SOURCES)
    jitted = [obj for mod in (kernel, kernel_hold) for obj in vars(mod).values()
              if isinstance(obj, numba.core.registry.CPUDispatcher)]
    assert len(jitted) >= 7
    for disp in jitted:
        assert Path(disp.py_func.__code__.co_filename).name in kernel.KERNEL_SOURCES, disp
        if disp.targetoptions.get('inline') != 'always':    # inlined: has no cache entry
            assert disp.py_func.__qualname__.endswith('_' + kernel.KERNEL_DIGEST), disp


def test_source_digest_changes_with_any_byte(tmp_path):
    a, b = tmp_path / 'a.py', tmp_path / 'b.py'
    a.write_text('x = 1\n')
    b.write_text('y = 2\n')
    d = source_digest([a, b])
    assert len(d) == 12 and d == source_digest([a, b])
    b.write_text('y = 3\n')
    assert source_digest([a, b]) != d

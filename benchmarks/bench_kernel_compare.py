"""Old kernels against new in one run: interleaved repeats, best of each.

The old tree is a copy of the package renamed ``squeal_old`` (so both import side by
side), made from a commit with::

    mkdir -p /tmp/kbench && git archive <commit> squeal_ros | tar -x -C /tmp/kbench
    mv /tmp/kbench/squeal_ros /tmp/kbench/squeal_old
    grep -rl squeal_ros /tmp/kbench/squeal_old --include=*.py \
        | xargs sed -i s/squeal_ros/squeal_old/g

Run: .venv/bin/python benchmarks/bench_kernel_compare.py /tmp/kbench [repeats [case text]]
Each repeat measures every case with the old and the new kernel (order alternating),
each over ``BUDGET`` CPU seconds (process_time); the best of the repeats is printed, with
the load average before and after (the machine is shared: best-of is the load-robust
figure), and the rate of the fastest single call (10 ms of simulated time, wall clock)
over all repeats, which a loaded machine disturbs least.
"""
import os
import sys
import time

os.environ.setdefault('NUMBA_NUM_THREADS', '1')
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
sys.path.insert(1, sys.argv[1])

import squeal_old.model.iteration as old_iteration  # noqa: E402
from bench_core import lowest_modes  # noqa: E402
from squeal_ros.model.iteration import Simulator  # noqa: E402
from squeal_ros.model.system import build_model  # noqa: E402
from squeal_ros.params.paramfile import resolve  # noqa: E402

BUDGET = 0.4


def speed(make, model):
    """Simulated seconds per second: over BUDGET CPU seconds, and in its fastest call
    (wall clock, perf_counter: process_time ticks too coarsely for one call here)."""
    sim = make(model, 'fast')
    sim.advance(1000)                       # compile / warm up
    block = max(1000, int(0.01 / model.time_step))
    start = time.process_time()
    n = 0
    fastest = float('inf')
    while time.process_time() - start < BUDGET:
        t0 = time.perf_counter()
        sim.advance(block)
        fastest = min(fastest, time.perf_counter() - t0)
        n += block
    return n * model.time_step / (time.process_time() - start), block * model.time_step / fastest


def main():
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 15
    base = resolve([os.path.join(ROOT, 'config', 'wheel.yaml')])
    mn = lowest_modes(50)
    fifty = dict(base, **{'modes.m': [m for m, _ in mn], 'modes.n': [n for _, n in mn],
                          'modes.loss_factor': [0.02], 'time_step': 2e-6})
    cases = {f'5 modes, {s}': build_model(dict(base, integration=s))
             for s in ('paper', 'linear_hold', 'quadratic_hold')}
    cases.update({f'50 modes, {s}': build_model(dict(fifty, integration=s))
                  for s in ('paper', 'linear_hold', 'quadratic_hold')})
    if len(sys.argv) > 3:
        cases = {c: m for c, m in cases.items() if sys.argv[3] in c}
    kinds = {'old': old_iteration.Simulator, 'new': Simulator}
    best = {(c, k): (0.0, 0.0) for c in cases for k in kinds}
    print('load before:', os.getloadavg())
    for r in range(repeats):
        order = ('old', 'new') if r % 2 == 0 else ('new', 'old')
        for c, model in cases.items():
            for k in order:
                best[c, k] = tuple(map(max, best[c, k], speed(kinds[k], model)))
    print('load after:', os.getloadavg())
    print(f'sim s / CPU s, best of {repeats} repeats of {BUDGET} s; "call": the fastest '
          'single 10 ms call')
    print(f'{"case":<26} {"old":>8} {"new":>8} {"new/old":>8} {"call old":>9} '
          f'{"call new":>9} {"new/old":>8}')
    for c in cases:
        (o, oc), (n, nc) = best[c, 'old'], best[c, 'new']
        print(f'{c:<26} {o:>7.1f}x {n:>7.1f}x {n / o:>8.3f} {oc:>8.1f}x {nc:>8.1f}x '
              f'{nc / oc:>8.3f}')


if __name__ == '__main__':
    main()

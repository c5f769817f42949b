"""Held scalar inputs end on the newest value of each burst from a publisher in another
process, with the CPU loaded."""
# ---------------------------------------------------------------- held scalar inputs
import contextlib  # noqa: E402
import os  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time

from helpers import HELD

SCRIPTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'scripts')


#: messages per burst, bursts per input (5000: with one
#: BEST_EFFORT subscription 3 of 30 such bursts under the hog ended on an older value)
BURST, BURSTS = 5000, 10


@contextlib.contextmanager
def cpu_hog(n=2):
    """``n`` busy processes (one per core of the test machine) while the block runs."""
    procs = [subprocess.Popen([sys.executable, '-c', 'while True: pass']) for _ in range(n)]
    try:
        yield
    finally:
        for p in procs:
            p.kill()
            p.wait()


def test_held_inputs_end_on_the_last_value_of_each_burst_under_load(held_rig, ros_context):
    """Bursts from another process while two busy processes load the cores: each burst's
    last value (sent RELIABLE) is the one in force, for each held input."""
    wheel, _ = held_rig
    env = {**os.environ, 'ROS_DOMAIN_ID': str(ros_context.get_domain_id()), 'SUBS': '2'}
    child = subprocess.Popen([sys.executable, os.path.join(SCRIPTS, 'held_publisher.py'), *HELD],
                             stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env)
    wrong = []
    try:
        assert child.stdout.readline().startswith('ready 2')
        time.sleep(0.5)
        with cpu_hog():
            for topic, (value, in_force) in HELD.items():
                k = 0
                for burst in range(BURSTS):
                    start, step = value(k), value(k + 1) - value(k)
                    child.stdin.write(f'{topic} {start!r} {step!r} {BURST}\n')
                    child.stdin.flush()
                    assert child.stdout.readline().strip() == 'done'
                    k += BURST
                    last = start + BURST * step
                    end = time.monotonic() + 5
                    while time.monotonic() < end and in_force(wheel) != last:
                        time.sleep(0.01)
                    time.sleep(0.1)      # a straggler of the burst must not win afterwards
                    if in_force(wheel) != last:
                        wrong.append((topic, burst, in_force(wheel), last))
    finally:
        child.stdin.close()
        child.wait(timeout=10)
    assert not wrong, f'{len(wrong)} bursts did not end on their last value: {wrong[:5]}'

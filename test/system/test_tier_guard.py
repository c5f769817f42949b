"""The tier guard (test/tier_guard.py) fails a unit or ros test that starts what its tier
may not, names it and says where the test belongs; what a library starts for itself is
not the test's.  (Here, in the system tier, no guard of its own is on.)"""
import subprocess
import sys

import pytest

from tier_guard import forbid


def _started(tier, what, start):
    with pytest.raises(pytest.fail.Exception) as failure:
        with forbid(tier, what):
            start()
    return str(failure.value)


def test_a_process_started_by_a_unit_or_ros_test_fails_it():
    for tier, what in (('unit', {'process', 'rclpy'}), ('ros', {'process'})):
        message = _started(tier, what, lambda: subprocess.run([sys.executable, '-c', 'pass'],
                                                              check=True))
        assert f'the {tier} tier starts no' in message and 'a process' in message
        assert message.endswith('it belongs in test/system'), message


def test_an_rclpy_context_started_by_a_unit_test_fails_it_and_belongs_in_ros():
    import rclpy
    from rclpy.context import Context
    from conftest import next_domain_id

    def start():
        ctx = Context()
        rclpy.init(context=ctx, domain_id=next_domain_id())
        rclpy.try_shutdown(context=ctx)

    message = _started('unit', {'process', 'rclpy'}, start)
    assert 'an rclpy context' in message and message.endswith('it belongs in test/ros')
    with forbid('ros', {'process'}):     # the ros tier may
        start()


def test_a_process_a_library_starts_for_itself_is_not_the_tests():
    library = compile('import subprocess, sys\n'
                      'subprocess.run([sys.executable, "-c", "pass"], check=True)\n',
                      '/usr/lib/python3/some_library.py', 'exec')
    with forbid('unit', {'process', 'rclpy'}):
        exec(library, {})

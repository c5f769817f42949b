"""The unit tier: core code only, no rclpy context and no process (test/tier_guard.py)."""
from tier_guard import guard_hooks

pytest_runtest_setup, pytest_runtest_call, pytest_runtest_teardown = \
    guard_hooks('unit', {'process', 'rclpy'})

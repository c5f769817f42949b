"""Parameters of the ROS nodes (not of the physics), added to the one schema.

Kept apart from :mod:`squeal_ros.params` only to separate the physics from the
adapters; importing this module registers the specs, and
:mod:`squeal_ros.params.paramfile` imports it, so params files may carry them.
"""
from .schema import BOOL, DOUBLE, STRING, Spec, register

WHEEL_SPECS = (
    Spec('autostart', BOOL, True, '',
         'Configure and activate the (lifecycle) wheel at start-up, so it streams at once; '
         'false: stay unconfigured until a lifecycle manager configures it.',
         read_only=True, group='wheel'),
    Spec('real_time_factor', DOUBLE, 1.0, '',
         'Simulated seconds per steady-clock second: 1 = real time, 2 = twice as fast, '
         '0 = as fast as possible.', low=0.0, high=1000.0, group='wheel'),
    Spec('block_duration', DOUBLE, 0.01, 's',
         'Simulated duration of one published block (rounded to whole samples).',
         low=1e-4, high=1.0, group='wheel'),
    Spec('lockstep', BOOL, False, '',
         'Advance block k+1 only after a control_force block for it arrived (or '
         'lockstep_timeout passed): deterministic closed loops with slow controllers.',
         group='wheel'),
    Spec('lockstep_timeout', DOUBLE, 1.0, 's',
         'Steady-clock time the lockstep wheel waits for a control block before it '
         'advances without one (counted as late).', low=0.0, low_open=True, high=3600.0,
         group='wheel'),
    Spec('control_watchdog', DOUBLE, 0.5, 's',
         'Steady-clock time after the last control_force message at which the held '
         'control force returns to zero; 0 disables the watchdog.', low=0.0, high=3600.0,
         group='wheel'),
    Spec('max_control_force', DOUBLE, 1000.0, 'N',
         'Largest |control force| accepted; larger values are refused as absurd.',
         low=0.0, low_open=True, group='wheel'),
    Spec('publish_clock', BOOL, True, '',
         'Publish simulation time on /clock (rosgraph_msgs/Clock).', group='wheel'),
    Spec('vehicle.file', STRING, '', '',
         'Vehicle file (config/vehicles/, docs/railway.md): at configure, the parameters it '
         'sets (wheel, load, contact, polach law, bogie, receiver, its parameters:) replace '
         "the wheel's (in the squeal commands too); '' = none. The operating point "
         '(V, U, s_x) comes from crabbing_speed, '
         'friction.* or a route node.', read_only=True, group='wheel'),
    Spec('diagnostics_period', DOUBLE, 1.0, 's',
         'Steady-clock period of /diagnostics messages.', low=0.05, high=60.0,
         group='wheel'),
)

register(*WHEEL_SPECS)


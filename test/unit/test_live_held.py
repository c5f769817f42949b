"""The held-input order of the live core, without ROS (squeal_ros/live/held.py)."""
from squeal_ros.live.held import NewestFirst


def test_duplicates_and_stragglers_are_dropped_and_the_newest_wins():
    held = NewestFirst(['crabbing_speed', 'control_force'])
    # a RELIABLE burst seen on both subscriptions, interleaved: stamp 1..5 twice
    reliable = [1, 2, 3, 4, 5]
    best_effort = [2, 5]            # copies, one of them before the reliable one
    order = [1, 2, 2, 5, 3, 4, 5]   # how the two readers' callbacks may come
    applied = [s for s in order if held.newer('crabbing_speed', s)]
    assert applied == [1, 2, 5]     # 3 and 4 are older than 5: never in force after it
    assert applied[-1] == max(reliable + best_effort)
    assert held.duplicates['crabbing_speed'] == len(order) - len(applied)
    # topics are independent; a message without a stamp always applies
    assert held.newer('control_force', 3)
    assert held.newer('control_force', None) and held.newer('control_force', 0)
    held.forget('crabbing_speed')
    assert held.newer('crabbing_speed', 1)

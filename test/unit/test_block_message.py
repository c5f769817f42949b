"""The wheel's reused block message (nodes/blocks.py BlockMessage) carries the contract."""
import numpy as np
import pytest

from squeal_ros.nodes.blocks import BlockMessage, make_block, make_rows, read_block


def test_reused_message_equals_a_new_one_and_follows_the_block_length():
    rng = np.random.default_rng(3)
    bm = BlockMessage()
    for n in (1667, 1667, 5, 1667):
        t = (1000 + np.arange(n)) * 6e-6
        x = rng.standard_normal(n)
        msg = bm.fill(t.tobytes(), x)           # the times as bytes, as the wheel passes them
        assert msg == make_block(t, x)
        tt, xx = read_block(msg)
        assert np.array_equal(tt, t) and np.array_equal(xx, x)
        assert [d.size for d in msg.layout.dim] == [2, n]
        assert [d.stride for d in msg.layout.dim] == [2 * n, n]


def test_rows_of_observers_and_non_contiguous_rows():
    t = np.arange(4) * 1e-3
    obs = np.arange(12.0).reshape(4, 3).T        # rows are strided views
    msg = BlockMessage().fill(t, *obs)
    assert msg == make_rows((t, *obs))


def test_rows_of_unequal_length_are_refused():
    with pytest.raises(ValueError, match='unequal length'):
        BlockMessage().fill(np.arange(3.0), np.arange(4.0))


def test_unequal_rows_are_refused_after_a_good_block_too():
    bm = BlockMessage()
    bm.fill(np.arange(3.0), np.arange(3.0))
    with pytest.raises(ValueError, match='unequal length'):
        bm.fill(np.arange(3.0), np.arange(4.0))

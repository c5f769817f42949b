"""A noisy tone as the wheel publishes it: the samples and their serialized blocks."""
import numpy as np
from rclpy.serialization import serialize_message

from squeal_ros.nodes.blocks import make_block


def tone_blocks(n_blocks: int, size: int = 1667, seed: int = 0):
    """(t, v) and the CDR blocks of a noisy tone, as the wheel publishes them."""
    rng = np.random.default_rng(seed)
    t = np.arange(n_blocks * size) * 6e-6
    v = 5e-5 * np.sin(2 * np.pi * 6460 * t) + 1e-7 * rng.standard_normal(t.size)
    raws = [serialize_message(make_block(t[i:i + size], v[i:i + size]))
            for i in range(0, t.size, size)]
    return t, v, raws

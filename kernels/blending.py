# SPDX-License-Identifier: GPL-3.0-or-later
"""How a bake enters a color attribute: scaled, put into one channel or all three, and
blended with the values the attribute had.  See docs/design.md."""

import numpy as np

from .vectors import LUMINANCE

_LUMINANCE = LUMINANCE.astype(np.float32)   # the bake's rows are float32
# What a new attribute holds before the bake: Blender's own start for a new color attribute.
NEW_ATTRIBUTE = (1.0, 1.0, 1.0, 1.0)


def baked_values(rgba, channel):
    """What the bake puts in: its RGB (N, 3), or its luminance (N, 1) for one channel."""
    if channel == 'RGB':
        return rgba[:, :3]
    return (rgba[:, :3] @ _LUMINANCE)[:, None]


def largest_magnitude(rgba, channel):
    """The largest magnitude of a value the bake puts in, over every element and channel (0
    for none): Normalize divides by it, so a negative light's bake keeps its sign."""
    values = baked_values(rgba, channel)
    return float(np.abs(values).max()) if values.size else 0.0


def combined(rgba, existing, blend_mode, channel, divisor=1.0):
    """RGBA rows (N, 4) float32 to write: the bake ``rgba`` (N, 4) over ``divisor`` (Normalize
    divides by the largest magnitude, which so becomes exactly 1 or -1), in ``channel``, blended by
    ``blend_mode`` with ``existing`` (N, 4) (None: a new attribute, which the bake replaces).
    Every channel the bake does not take keeps its value, an RGB bake's alpha too."""
    out = np.empty((len(rgba), 4), np.float32)
    out[:] = NEW_ATTRIBUTE if existing is None else existing
    columns = slice(0, 3) if channel == 'RGB' else slice('RGBA'.index(channel), 'RGBA'.index(channel) + 1)
    values = baked_values(rgba, channel)
    if divisor != 1.0:
        values = values / np.float32(divisor)
    if existing is None or blend_mode == 'REPLACE':
        out[:, columns] = values
    elif blend_mode == 'MULTIPLY':
        out[:, columns] *= values
    else:
        out[:, columns] += values
    return out


def clamped_rows(rgba, channel):
    """How many rows have a written channel outside 0..1, where 8-bit storage clamps it."""
    columns = rgba[:, :3] if channel == 'RGB' else rgba[:, ['RGBA'.index(channel)]]
    return int(np.count_nonzero(np.any((columns > 1.0) | (columns < 0.0), axis=1)))

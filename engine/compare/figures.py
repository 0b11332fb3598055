# SPDX-License-Identifier: GPL-3.0-or-later
"""The comparison's composite images, drawn in numpy: the contact sheet and the chart.
See docs/design.md."""

import math

import numpy as np

from .text import draw_text, line_height, text_width

LABEL_SIZE, NOTE_SIZE = 16, 11  # pixels


BACKGROUND = (24, 24, 28)
TEXT = (235, 235, 235)
FAMILY_COLORS = {'REFERENCE': (170, 170, 170), 'SQRT_TABLE': (235, 150, 60), 'INTEGRATED': (80, 150, 235)}


def downscale(image, factor, keep_maximum=False):
    """Shrink by an integer factor: the mean of each block, or its maximum (so a mask's
    single white pixel survives)."""
    height, width = (image.shape[0] // factor) * factor, (image.shape[1] // factor) * factor
    blocks = image[:height, :width].reshape(height // factor, factor, width // factor, factor, -1)
    reduced = blocks.max(axis=(1, 3)) if keep_maximum else blocks.mean(axis=(1, 3)).round()
    return reduced.astype(np.uint8)


def contact_sheet(cells, columns=4, factor=2):
    """A grid of labelled tiles; ``cells`` is a list of (label, image (H, W, 3) uint8, is_mask)."""
    tiles = [(label, downscale(image, factor, keep_maximum=is_mask)) for label, image, is_mask in cells]
    tile_height, tile_width = tiles[0][1].shape[:2]
    label_height = line_height(LABEL_SIZE) + 8
    rows = math.ceil(len(tiles) / columns)
    gap = 8
    sheet = np.empty((rows * (tile_height + label_height + gap) + gap,
                      columns * (tile_width + gap) + gap, 3), np.uint8)
    sheet[...] = BACKGROUND
    for number, (label, tile) in enumerate(tiles):
        row, column = divmod(number, columns)
        x = gap + column * (tile_width + gap)
        y = gap + row * (tile_height + label_height + gap)
        draw_text(sheet, x, y + 4, label, LABEL_SIZE)
        sheet[y + label_height:y + label_height + tile_height, x:x + tile_width] = tile
    return sheet


def bar_chart(rows, title_left, title_right):
    """Two horizontal bar charts side by side, one row per method.

    ``rows`` holds (label, family, left value, left text, right value, right text); the
    right panel is logarithmic (an error spans decades), zero drawn as no bar.
    """
    label_width = max(text_width(label, LABEL_SIZE) for label, *_ in rows) + 24
    bar_width, row_height, top = 440, 34, 56
    width = label_width + 2 * (bar_width + 150)
    image = np.empty((top + row_height * len(rows) + 16, width, 3), np.uint8)
    image[...] = BACKGROUND
    left_x = label_width
    right_x = label_width + bar_width + 150
    draw_text(image, left_x, 16, title_left, LABEL_SIZE)
    draw_text(image, right_x, 16, title_right, LABEL_SIZE)
    left_max = max(row[2] for row in rows) or 1.0
    positive = [row[4] for row in rows if row[4] > 0]
    low = math.floor(math.log10(min(positive))) if positive else -4
    high = math.ceil(math.log10(max(positive))) if positive else 0
    high = max(high, low + 1)
    for number, (label, family, left, left_text, right, right_text) in enumerate(rows):
        y = top + number * row_height
        color = FAMILY_COLORS.get(family, TEXT)
        draw_text(image, 12, y + 8, label, LABEL_SIZE)
        length = int(bar_width * left / left_max)
        image[y + 4:y + row_height - 6, left_x:left_x + length] = color
        draw_text(image, left_x + length + 8, y + 8, left_text, LABEL_SIZE)
        if right > 0:
            fraction = (math.log10(right) - low) / (high - low)
            length = max(2, int(bar_width * fraction))
        else:
            length = 0
        image[y + 4:y + row_height - 6, right_x:right_x + length] = color
        draw_text(image, right_x + length + 8, y + 8, right_text, LABEL_SIZE)
    draw_text(image, right_x, top + row_height * len(rows) + 2, f"log scale, 1e{low} to 1e{high}", NOTE_SIZE)
    return image

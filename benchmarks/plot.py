# SPDX-License-Identifier: GPL-3.0-or-later
"""The benchmark's log-log plot, drawn in numpy with the comparison's text drawing."""

import math

import numpy as np

from lambert_bake.engine.compare.figures import BACKGROUND, LABEL_SIZE, NOTE_SIZE, TEXT
from lambert_bake.engine.compare.text import draw_text, text_width

SERIES_COLORS = [(170, 170, 170), (235, 150, 60), (80, 150, 235), (120, 200, 120), (220, 90, 90),
                 (200, 120, 220), (240, 220, 90)]


def _draw_segment(image, start, end, color, width=2):
    steps = int(max(abs(end[0] - start[0]), abs(end[1] - start[1]), 1)) * 2
    xs = np.linspace(start[0], end[0], steps).round().astype(int)
    ys = np.linspace(start[1], end[1], steps).round().astype(int)
    height, image_width = image.shape[:2]
    for dx in range(width):
        for dy in range(width):
            inside = (xs + dx >= 0) & (xs + dx < image_width) & (ys + dy >= 0) & (ys + dy < height)
            image[ys[inside] + dy, xs[inside] + dx] = color


def log_log_plot(series, title, x_label, y_label, markers=(), size=(1280, 640)):
    """Lines on log-log axes; ``series`` maps a label to [(x, y), ...] with positive values.
    ``markers`` are (text, x, y, series label) points drawn unconnected, in that series' colour."""
    width, height = size
    image = np.empty((height, width, 3), np.uint8)
    image[...] = BACKGROUND
    left, right, top, bottom = 110, width - 330, 50, height - 70
    points = [point for values in series.values() for point in values] + [(x, y) for _, x, y, _ in markers]
    x_low = math.floor(math.log10(min(x for x, _ in points)))
    x_high = math.ceil(math.log10(max(x for x, _ in points)))
    y_low = math.floor(math.log10(min(y for _, y in points)))
    y_high = math.ceil(math.log10(max(y for _, y in points)))
    x_high, y_high = max(x_high, x_low + 1), max(y_high, y_low + 1)

    def place(x, y):
        return (left + (math.log10(x) - x_low) / (x_high - x_low) * (right - left),
                bottom - (math.log10(y) - y_low) / (y_high - y_low) * (bottom - top))
    grid = (60, 60, 66)
    for decade in range(x_low, x_high + 1):
        x = int(place(10.0 ** decade, 10.0 ** y_low)[0])
        image[top:bottom, x] = grid
        label = f"1e{decade}"
        draw_text(image, x - text_width(label, LABEL_SIZE) // 2, bottom + 10, label, LABEL_SIZE)
    for decade in range(y_low, y_high + 1):
        y = int(place(10.0 ** x_low, 10.0 ** decade)[1])
        image[y, left:right] = grid
        label = f"1e{decade}"
        draw_text(image, left - text_width(label, LABEL_SIZE) - 10, y - 7, label, LABEL_SIZE)
    draw_text(image, left, 14, title, LABEL_SIZE)
    draw_text(image, (left + right) // 2 - text_width(x_label, LABEL_SIZE) // 2, bottom + 38, x_label, LABEL_SIZE)
    draw_text(image, 10, top - 30, y_label, LABEL_SIZE)
    for number, (label, values) in enumerate(series.items()):
        color = SERIES_COLORS[number % len(SERIES_COLORS)]
        placed = [place(x, y) for x, y in sorted(values)]
        for start, end in zip(placed, placed[1:]):
            _draw_segment(image, start, end, color)
        for x, y in placed:
            image[int(y) - 3:int(y) + 4, int(x) - 3:int(x) + 4] = color
        legend_y = top + 10 + number * 26
        image[legend_y + 2:legend_y + 14, right + 20:right + 44] = color
        draw_text(image, right + 52, legend_y, label, LABEL_SIZE)
    colors = {label: SERIES_COLORS[number % len(SERIES_COLORS)] for number, label in enumerate(series)}
    for text, x, y, label in markers:
        px, py = (int(round(value)) for value in place(x, y))
        image[py - 5:py + 6, px - 5:px + 6] = colors.get(label, TEXT)
        draw_text(image, px + 10, py - 7, text, NOTE_SIZE)
    return image

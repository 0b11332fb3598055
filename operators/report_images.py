# SPDX-License-Identifier: GPL-3.0-or-later
"""The comparison's composite images, drawn in numpy: the contact sheet and the chart.

Blender's OpenImageIO is built without FreeType, so it cannot draw text; labels use the
small bitmap font below (5 x 7 cells, upper case, digits and a few signs).
"""

import math

import numpy as np

_GLYPHS = {
    'A': ".###. #...# #...# ##### #...# #...# #...#", 'B': "####. #...# #...# ####. #...# #...# ####.",
    'C': ".###. #...# #.... #.... #.... #...# .###.", 'D': "####. #...# #...# #...# #...# #...# ####.",
    'E': "##### #.... #.... ####. #.... #.... #####", 'F': "##### #.... #.... ####. #.... #.... #....",
    'G': ".###. #...# #.... #.### #...# #...# .####", 'H': "#...# #...# #...# ##### #...# #...# #...#",
    'I': ".###. ..#.. ..#.. ..#.. ..#.. ..#.. .###.", 'J': "..### ...#. ...#. ...#. ...#. #..#. .##..",
    'K': "#...# #..#. #.#.. ##... #.#.. #..#. #...#", 'L': "#.... #.... #.... #.... #.... #.... #####",
    'M': "#...# ##.## #.#.# #.#.# #...# #...# #...#", 'N': "#...# #...# ##..# #.#.# #..## #...# #...#",
    'O': ".###. #...# #...# #...# #...# #...# .###.", 'P': "####. #...# #...# ####. #.... #.... #....",
    'Q': ".###. #...# #...# #...# #.#.# #..#. .##.#", 'R': "####. #...# #...# ####. #.#.. #..#. #...#",
    'S': ".#### #.... #.... .###. ....# ....# ####.", 'T': "##### ..#.. ..#.. ..#.. ..#.. ..#.. ..#..",
    'U': "#...# #...# #...# #...# #...# #...# .###.", 'V': "#...# #...# #...# #...# #...# .#.#. ..#..",
    'W': "#...# #...# #...# #.#.# #.#.# #.#.# .#.#.", 'X': "#...# #...# .#.#. ..#.. .#.#. #...# #...#",
    'Y': "#...# #...# .#.#. ..#.. ..#.. ..#.. ..#..", 'Z': "##### ....# ...#. ..#.. .#... #.... #####",
    '0': ".###. #...# #..## #.#.# ##..# #...# .###.", '1': "..#.. .##.. ..#.. ..#.. ..#.. ..#.. .###.",
    '2': ".###. #...# ....# ...#. ..#.. .#... #####", '3': "####. ....# ....# .###. ....# ....# ####.",
    '4': "...#. ..##. .#.#. #..#. ##### ...#. ...#.", '5': "##### #.... ####. ....# ....# #...# .###.",
    '6': "..##. .#... #.... ####. #...# #...# .###.", '7': "##### ....# ...#. ..#.. .#... .#... .#...",
    '8': ".###. #...# #...# .###. #...# #...# .###.", '9': ".###. #...# #...# .#### ....# ...#. .##..",
    ' ': "..... ..... ..... ..... ..... ..... .....", '.': "..... ..... ..... ..... ..... .##.. .##..",
    ',': "..... ..... ..... ..... .##.. ..#.. .#...", '%': "##... ##..# ...#. ..#.. .#... #..## ...##",
    '_': "..... ..... ..... ..... ..... ..... #####", '-': "..... ..... ..... ##### ..... ..... .....",
    '/': "....# ...#. ...#. ..#.. .#... .#... #....", ':': "..... .##.. .##.. ..... .##.. .##.. .....",
    '(': "...#. ..#.. .#... .#... .#... ..#.. ...#.", ')': ".#... ..#.. ...#. ...#. ...#. ..#.. .#...",
    '=': "..... ..... ##### ..... ##### ..... .....", '+': "..... ..#.. ..#.. ##### ..#.. ..#.. .....",
    '*': "..... #.#.# .###. ##### .###. #.#.# .....",
}
_BITMAPS = {char: np.array([[cell == '#' for cell in row] for row in rows.split()], bool)
            for char, rows in _GLYPHS.items()}
GLYPH_WIDTH, GLYPH_HEIGHT = 6, 8  # cell plus one pixel of spacing

BACKGROUND = (24, 24, 28)
TEXT = (235, 235, 235)
FAMILY_COLORS = {'REFERENCE': (170, 170, 170), 'SQRT_TABLE': (235, 150, 60), 'INTEGRATED': (80, 150, 235)}


def text_width(text, scale):
    return len(text) * GLYPH_WIDTH * scale


def draw_text(image, x, y, text, scale=2, color=TEXT):
    """Draw ``text`` (upper-cased) with its top left at (x, y), clipped to the image."""
    height, width = image.shape[:2]
    for char in text.upper():
        bitmap = _BITMAPS.get(char, _BITMAPS['*'])
        cells = np.kron(bitmap, np.ones((scale, scale), bool))
        top, left = y, x
        bottom, right = min(top + cells.shape[0], height), min(left + cells.shape[1], width)
        if top >= 0 and left >= 0 and bottom > top and right > left:
            region = image[top:bottom, left:right]
            region[cells[:bottom - top, :right - left]] = color
        x += GLYPH_WIDTH * scale


def downscale(image, factor, keep_maximum=False):
    """Shrink by an integer factor: the mean of each block, or its maximum (so a mask's
    single white pixel survives)."""
    height, width = (image.shape[0] // factor) * factor, (image.shape[1] // factor) * factor
    blocks = image[:height, :width].reshape(height // factor, factor, width // factor, factor, -1)
    reduced = blocks.max(axis=(1, 3)) if keep_maximum else blocks.mean(axis=(1, 3)).round()
    return reduced.astype(np.uint8)


def contact_sheet(cells, columns=4, factor=2, label_scale=2):
    """A grid of labelled tiles; ``cells`` is a list of (label, image (H, W, 3) uint8, is_mask)."""
    tiles = [(label, downscale(image, factor, keep_maximum=is_mask)) for label, image, is_mask in cells]
    tile_height, tile_width = tiles[0][1].shape[:2]
    label_height = GLYPH_HEIGHT * label_scale + 8
    rows = math.ceil(len(tiles) / columns)
    gap = 8
    sheet = np.empty((rows * (tile_height + label_height + gap) + gap,
                      columns * (tile_width + gap) + gap, 3), np.uint8)
    sheet[...] = BACKGROUND
    for number, (label, tile) in enumerate(tiles):
        row, column = divmod(number, columns)
        x = gap + column * (tile_width + gap)
        y = gap + row * (tile_height + label_height + gap)
        draw_text(sheet, x, y + 4, label, label_scale)
        sheet[y + label_height:y + label_height + tile_height, x:x + tile_width] = tile
    return sheet


def bar_chart(rows, title_left, title_right):
    """Two horizontal bar charts side by side, one row per method.

    ``rows`` holds (label, family, left value, left text, right value, right text); the
    right panel is logarithmic (an error spans decades), zero drawn as no bar.
    """
    scale = 2
    label_width = max(text_width(label, scale) for label, *_ in rows) + 24
    bar_width, row_height, top = 440, 34, 56
    width = label_width + 2 * (bar_width + 150)
    image = np.empty((top + row_height * len(rows) + 16, width, 3), np.uint8)
    image[...] = BACKGROUND
    left_x = label_width
    right_x = label_width + bar_width + 150
    draw_text(image, left_x, 16, title_left, scale)
    draw_text(image, right_x, 16, title_right, scale)
    left_max = max(row[2] for row in rows) or 1.0
    positive = [row[4] for row in rows if row[4] > 0]
    low = math.floor(math.log10(min(positive))) if positive else -4
    high = math.ceil(math.log10(max(positive))) if positive else 0
    high = max(high, low + 1)
    for number, (label, family, left, left_text, right, right_text) in enumerate(rows):
        y = top + number * row_height
        color = FAMILY_COLORS.get(family, TEXT)
        draw_text(image, 12, y + 8, label, scale)
        length = int(bar_width * left / left_max)
        image[y + 4:y + row_height - 6, left_x:left_x + length] = color
        draw_text(image, left_x + length + 8, y + 8, left_text, scale)
        if right > 0:
            fraction = (math.log10(right) - low) / (high - low)
            length = max(2, int(bar_width * fraction))
        else:
            length = 0
        image[y + 4:y + row_height - 6, right_x:right_x + length] = color
        draw_text(image, right_x + length + 8, y + 8, right_text, scale)
    draw_text(image, right_x, top + row_height * len(rows) + 2, f"LOG SCALE 1E{low} TO 1E{high}", 1)
    return image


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
        label = f"1E{decade}"
        draw_text(image, x - text_width(label, 2) // 2, bottom + 10, label, 2)
    for decade in range(y_low, y_high + 1):
        y = int(place(10.0 ** x_low, 10.0 ** decade)[1])
        image[y, left:right] = grid
        label = f"1E{decade}"
        draw_text(image, left - text_width(label, 2) - 10, y - 7, label, 2)
    draw_text(image, left, 14, title, 2)
    draw_text(image, (left + right) // 2 - text_width(x_label, 2) // 2, bottom + 38, x_label, 2)
    draw_text(image, 10, top - 30, y_label, 2)
    for number, (label, values) in enumerate(series.items()):
        color = SERIES_COLORS[number % len(SERIES_COLORS)]
        placed = [place(x, y) for x, y in sorted(values)]
        for start, end in zip(placed, placed[1:]):
            _draw_segment(image, start, end, color)
        for x, y in placed:
            image[int(y) - 3:int(y) + 4, int(x) - 3:int(x) + 4] = color
        legend_y = top + 10 + number * 26
        image[legend_y + 2:legend_y + 14, right + 20:right + 44] = color
        draw_text(image, right + 52, legend_y, label, 2)
    colors = {label: SERIES_COLORS[number % len(SERIES_COLORS)] for number, label in enumerate(series)}
    for text, x, y, label in markers:
        px, py = (int(round(value)) for value in place(x, y))
        image[py - 5:py + 6, px - 5:px + 6] = colors.get(label, TEXT)
        draw_text(image, px + 10, py - 7, text, 1)
    return image

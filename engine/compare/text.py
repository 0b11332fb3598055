# SPDX-License-Identifier: GPL-3.0-or-later
"""Text for the comparison's images, drawn into numpy arrays: Blender's interface font where
Blender can draw text into an image, else a 5 x 7 bitmap font.  See docs/design.md."""

import math

import blf
import bpy  # noqa: F401  (imbuf can only be imported once bpy is)
import numpy as np

GLYPHS = {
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
BITMAPS = {char: np.array([[cell == '#' for cell in row] for row in rows.split()], bool)
            for char, rows in GLYPHS.items()}
GLYPH_WIDTH, GLYPH_HEIGHT = 6, 8  # cell plus one pixel of spacing


class BitmapFont:
    """The 5 x 7 bitmap font, scaled by whole pixels: a label of ``size`` pixels has cells of
    ``max(1, round(size / GLYPH_HEIGHT))`` pixels."""

    @staticmethod
    def _scale(size):
        return max(1, round(size / GLYPH_HEIGHT))

    def width(self, text, size):
        return len(text) * GLYPH_WIDTH * self._scale(size)

    def line_height(self, size):
        return GLYPH_HEIGHT * self._scale(size)

    def coverage(self, text, size):
        """(coverage (h, w) float32, left and top overhang): the text's ink, upper-cased."""
        scale = self._scale(size)
        cells = [np.pad(BITMAPS.get(char, BITMAPS['*']), ((0, 1), (0, 1))) for char in text.upper()]
        if not cells:
            return np.zeros((self.line_height(size), 0), np.float32), 0
        ink = np.kron(np.hstack(cells), np.ones((scale, scale), bool))
        return ink.astype(np.float32), 0


class BlenderFont:
    """Blender's interface font, drawn by ``blf`` into an ``imbuf`` image (Blender 5.x)."""

    FONT_ID = 0

    def __init__(self):
        import imbuf
        self._imbuf = imbuf
        self._metrics = {}

    def _line(self, size):
        """Ascent and descent at ``size`` pixels: fixed per size, whatever the text."""
        if size not in self._metrics:
            blf.size(self.FONT_ID, size)
            ascent = blf.dimensions(self.FONT_ID, "ÁÉÍÓÚÕÂ")[1]
            descent = blf.dimensions(self.FONT_ID, "Hgjpqy")[1] - blf.dimensions(self.FONT_ID, "H")[1]
            self._metrics[size] = (math.ceil(ascent), math.ceil(descent))
        return self._metrics[size]

    def width(self, text, size):
        blf.size(self.FONT_ID, size)
        return math.ceil(blf.dimensions(self.FONT_ID, text)[0])

    def line_height(self, size):
        return sum(self._line(size))

    def coverage(self, text, size):
        ascent, descent = self._line(size)
        pad = math.ceil(size / 4) + 2   # room for glyphs that reach beyond their advance
        width, height = self.width(text, size) + 2 * pad, ascent + descent + 2 * pad
        scratch = self._imbuf.new((width, height))
        try:
            with blf.bind_imbuf(self.FONT_ID, scratch):
                blf.color(self.FONT_ID, 1.0, 1.0, 1.0, 1.0)   # the alpha it writes is the coverage
                blf.position(self.FONT_ID, pad, pad + descent, 0)
                blf.draw_buffer(self.FONT_ID, text)
            with scratch.with_buffer() as pixels:
                # The image's row 0 is its bottom.
                alpha = np.asarray(pixels)[::-1, :, 3].astype(np.float32) / 255.0
        finally:
            scratch.free()
        return alpha, pad


FONT = BlenderFont() if hasattr(blf, 'bind_imbuf') else BitmapFont()


def text_width(text, size):
    return FONT.width(text, size)


def line_height(size):
    return FONT.line_height(size)


def draw_text(image, x, y, text, size=18, color=(235, 235, 235), font=None):
    """Blend ``text`` onto the (H, W, 3) uint8 ``image`` with its top left at (x, y), clipped
    to the image; ``size`` is the font size in pixels, ``color`` 8-bit RGB."""
    coverage, overhang = (font or FONT).coverage(text, size)
    top, left = int(y) - overhang, int(x) - overhang
    height, width = image.shape[:2]
    y0, x0 = max(top, 0), max(left, 0)
    y1, x1 = min(top + coverage.shape[0], height), min(left + coverage.shape[1], width)
    if y1 <= y0 or x1 <= x0:
        return
    alpha = coverage[y0 - top:y1 - top, x0 - left:x1 - left, None]
    region = image[y0:y1, x0:x1].astype(np.float32)
    blended = region + (np.asarray(color, np.float32) - region) * alpha
    image[y0:y1, x0:x1] = np.round(blended).astype(np.uint8)

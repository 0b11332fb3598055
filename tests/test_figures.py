# SPDX-License-Identifier: GPL-3.0-or-later
"""The comparison's labels: Blender's own text drawing where it can draw into an image, the
bitmap font where it cannot; both blended onto numpy images."""

import blf
import numpy as np
import pytest

from lambert_bake.engine.compare import text
from lambert_bake.engine.compare.figures import bar_chart, contact_sheet

blender_draws_text = pytest.mark.skipif(not hasattr(blf, 'bind_imbuf'),
                                        reason="this Blender cannot draw text into an image (blf.bind_imbuf)")


def test_the_font_is_blenders_where_it_can_draw_into_images():
    assert isinstance(text.FONT, text.BlenderFont) == hasattr(blf, 'bind_imbuf')


def test_bitmap_font_draws_its_glyphs_in_upper_case():
    font = text.BitmapFont()
    coverage, overhang = font.coverage("a1", 16)       # cells of 2 x 2 pixels
    assert overhang == 0 and coverage.shape == (16, 24) and font.width("a1", 16) == 24
    expected = np.kron(np.pad(text.BITMAPS['A'], ((0, 1), (0, 1))), np.ones((2, 2)))
    np.testing.assert_array_equal(coverage[:, :12], expected)
    image = np.zeros((20, 30, 3), np.uint8)
    text.draw_text(image, 3, 2, "a", 16, (10, 200, 30), font=font)
    np.testing.assert_array_equal(image[2:18, 3:15][expected.astype(bool)], np.tile([10, 200, 30], (int(expected.sum()), 1)))
    assert image.sum() == int(expected.sum()) * 240


def test_text_is_clipped_to_the_image():
    for font in [text.BitmapFont()] + ([text.BlenderFont()] if hasattr(blf, 'bind_imbuf') else []):
        image = np.zeros((10, 10, 3), np.uint8)
        text.draw_text(image, -5, -3, "WWWW", 16, (255, 255, 255), font=font)
        text.draw_text(image, 50, 50, "far away", 16, (255, 255, 255), font=font)
        assert image.max() == 255 and image.shape == (10, 10, 3)


@blender_draws_text
def test_blender_font_keeps_case_and_every_character():
    font = text.BlenderFont()
    upper, _ = font.coverage("A", 32)
    lower, _ = font.coverage("a", 32)
    # Same line height; a lower-case a is smaller, so its ink reaches less high.
    assert upper.shape[0] == lower.shape[0]
    assert np.nonzero(upper.max(axis=1) > 0.5)[0][0] < np.nonzero(lower.max(axis=1) > 0.5)[0][0] - 3
    for character in "Normalização_/%:.ÉñØ":
        coverage, _ = font.coverage(character, 24)
        assert coverage.max() > 0.5, character              # ink, not a blank
    coverage, _ = font.coverage("INTEGRATED 2001", 16)
    partial = (coverage > 0.05) & (coverage < 0.95)
    assert partial.sum() > 0.1 * (coverage >= 0.95).sum()   # anti-aliased edges
    assert font.width("INTEGRATED 2001", 16) > font.width("INTEGRATED", 16) > 0


@blender_draws_text
def test_blender_font_blends_its_coverage_in_the_labels_colour():
    font = text.BlenderFont()
    background = np.full((60, 220, 3), 20, np.uint8)
    image = background.copy()
    text.draw_text(image, 12, 12, "Side by side", 20, (220, 100, 40), font=font)
    coverage, overhang = font.coverage("Side by side", 20)
    top = left = 12 - overhang
    region = image[top:top + coverage.shape[0], left:left + coverage.shape[1]]
    expected = np.round(20 + (np.array([220, 100, 40]) - 20) * coverage[..., None]).astype(np.uint8)
    np.testing.assert_array_equal(region, expected)
    assert (image != background).any(axis=2).sum() == (np.round(coverage * 200) > 0).sum()
    # The text's top left is where it was asked for: the ink starts just right of x = 12.
    ink_columns = np.nonzero((image != background).any(axis=(0, 2)))[0]
    assert 12 <= ink_columns[0] <= 15


def test_contact_sheet_and_chart_carry_their_labels():
    tiles = [("REFERENCE", np.full((40, 60, 3), 90, np.uint8), False),
             ("REFERENCE mask", np.zeros((40, 60, 3), np.uint8), True)]
    sheet = contact_sheet(tiles, columns=2, factor=2)
    label_band = sheet[8:8 + text.line_height(16) + 8]
    assert (label_band > 200).any()                      # light text on the dark band
    rows = [("REFERENCE", 'REFERENCE', 100.0, "100.0", 0.0, "0.0000%"),
            ("INTEGRATED 21", 'INTEGRATED', 60.0, "60.0", 0.15, "0.1500%")]
    chart = bar_chart(rows, "M vertex-lights/s (kernel)", "Image error, paper eq. 6 (%)")
    assert chart.shape[1] > 2 * 440 and (chart[:, :text.text_width("INTEGRATED 21", 16) + 12] > 200).any()

# SPDX-License-Identifier: GPL-3.0-or-later
"""Images through the OpenImageIO that Blender bundles: read, compare, difference, write.
See docs/design.md."""

from dataclasses import dataclass
import math

import bpy
import numpy as np

from ..errors import BakeError
from .files import written_atomically


def openimageio():
    """The OpenImageIO module: a real Blender exposes it, the bpy module on request (4.4+)."""
    try:
        import OpenImageIO
    except ImportError:
        if not hasattr(bpy.utils, 'expose_bundled_modules'):
            raise BakeError("Comparing needs OpenImageIO, which this Blender does not bundle "
                            "(the bpy module exposes it from 4.4 on)") from None
        bpy.utils.expose_bundled_modules()
        import OpenImageIO
    return OpenImageIO


def read_image(path):
    oiio = openimageio()
    image = oiio.ImageBuf(str(path))
    if image.has_error or not image.read(force=True):
        raise BakeError("Could not read {path}: {why}", path=path, why=image.geterror())
    return image


def to_array(image):
    """The pixels as (height, width, channels) uint8."""
    return image.get_pixels(openimageio().UINT8)


def write_image(pixels, path):
    """Write an (H, W, C) uint8 array, or an ImageBuf, as an 8-bit image at ``path``."""
    oiio = openimageio()
    if isinstance(pixels, np.ndarray):
        height, width, channels = pixels.shape
        image = oiio.ImageBuf(oiio.ImageSpec(width, height, channels, oiio.UINT8))
        image.set_pixels(oiio.ROI(0, width, 0, height, 0, 1, 0, channels), np.ascontiguousarray(pixels))
    else:
        image = pixels
    with written_atomically(path) as partial:
        if not image.write(str(partial), oiio.UINT8):
            raise BakeError("Could not write {path}: {why}", path=path, why=image.geterror())


@dataclass(frozen=True)
class ImageDifference:
    """A render against the reference render, 8-bit RGB, as the paper measures it."""
    eq6_percent: float         # paper eq. 6: sum of |reference - method| / (3 x pixels), % of 255
    differing_fraction: float  # pixels where any channel differs at all
    max_abs_diff: int          # largest difference, in 8-bit levels
    psnr_db: float             # None when the images are identical


def compare_images(image, reference):
    """ImageBufAlgo.compare with a threshold of 0: every differing pixel fails."""
    oiio = openimageio()
    result = oiio.ImageBufAlgo.compare(image, reference, 0.0, 0.0)
    pixels = reference.spec().width * reference.spec().height
    return ImageDifference(
        eq6_percent=float(result.meanerror) * 100.0,
        differing_fraction=int(result.nfail) / pixels,
        max_abs_diff=int(round(float(result.maxerror) * 255.0)),
        psnr_db=float(result.PSNR) if math.isfinite(result.PSNR) else None)


def absolute_difference(image, reference, factor):
    """|image - reference| times ``factor``, clamped: small differences made visible."""
    algo = openimageio().ImageBufAlgo
    return algo.clamp(algo.mul(algo.absdiff(image, reference), float(factor)), 0.0, 1.0)


def difference_mask(image, reference):
    """The paper's Figure 2: white wherever any channel differs from the reference, black elsewhere."""
    algo = openimageio().ImageBufAlgo
    # Any difference is at least one 8-bit level, 1/255: scaled by 255 * 255 it clamps to 1.
    largest = algo.maxchan(algo.absdiff(image, reference))
    white = algo.clamp(algo.mul(largest, 255.0 * 255.0), 0.0, 1.0)
    return algo.channels(white, (0, 0, 0))


def absdiff_factor(largest_difference):
    """One scale for every absolute-difference image of a run: the largest difference
    becomes bright, and one 8-bit level stays visible (at most 64 times)."""
    return int(min(64, max(1, 255 // max(largest_difference, 1))))

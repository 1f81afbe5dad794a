"""Checks on written figures: which colours a PNG holds, rather than how large the file is.

A file-size bound says little: an empty 7-inch matplotlib axes at 120 dpi is already 13 kB.
"""

import matplotlib.image
import numpy as np

# matplotlib's default colour cycle (tab10, its first five), as RGB fractions
TAB_BLUE, TAB_ORANGE, TAB_GREEN, TAB_RED, TAB_PURPLE = ((0.122, 0.467, 0.706), (1.0, 0.498, 0.055),
                                                        (0.173, 0.627, 0.173), (0.839, 0.153, 0.157),
                                                        (0.580, 0.404, 0.741))
COLOUR_CYCLE = (TAB_BLUE, TAB_ORANGE, TAB_GREEN, TAB_RED, TAB_PURPLE)


def colour_pixels(png, rgb, tolerance: float = 0.02) -> int:
    """How many pixels of the PNG have the colour ``rgb`` (each channel within ``tolerance``).

    Anti-aliased lines keep their full colour only along their middle, so a 1-point line of length
    n pixels gives roughly n/2 such pixels."""
    image = matplotlib.image.imread(png)[..., :3]
    return int(np.all(np.abs(image - np.array(rgb)) < tolerance, axis=-1).sum())

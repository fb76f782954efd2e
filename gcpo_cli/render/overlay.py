"""Text drawn over a frame: what was commanded, what was measured, which constraints broke.

PIL's bundled font, so that a frame looks the same on every machine; ASCII only, because that
font has no Greek letters."""

from __future__ import annotations

import numpy as np
from PIL import Image, ImageDraw, ImageFont

WHITE = (255, 255, 255)
RED = (255, 90, 90)
GREY = (200, 200, 200)

Line = tuple[str, tuple[int, int, int]]


def _font(size: int) -> ImageFont.ImageFont:
    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1: one bitmap size
        return ImageFont.load_default()


def annotate(frame: np.ndarray, lines: list[Line]) -> np.ndarray:
    """``frame`` (H, W, 3) uint8 with ``lines`` written top left on a translucent dark box;
    the text scales with the frame's height."""
    image = Image.fromarray(frame)
    size = max(8, frame.shape[0] // 22)
    font = _font(size)
    pad, step = size // 3, int(size * 1.25)
    width = max(int(font.getlength(text)) for text, _ in lines) + 2 * pad
    box = Image.new(
        "RGBA", (min(width, frame.shape[1]), len(lines) * step + 2 * pad), (0, 0, 0, 140)
    )
    image.paste(box, (0, 0), box)
    draw = ImageDraw.Draw(image)
    for k, (text, colour) in enumerate(lines):
        draw.text((pad, pad + k * step), text, fill=colour, font=font)
    return np.asarray(image)

"""Frames to files: panels tiled into one picture, an MP4 streamed as it is rendered and a small
GIF for a README, each written under a temporary name and renamed into place when complete."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from PIL import Image

from gcpo_cli.errors import GcpoError


def require_packages() -> None:
    """imageio and its ffmpeg wheel are an extra (``gcpo[video]``): 70 MB no other stage needs."""
    try:
        import imageio  # noqa: F401
        import imageio_ffmpeg  # noqa: F401
    except ImportError as exc:
        raise GcpoError(
            f"gcpo render needs imageio and imageio-ffmpeg ({exc.name} is missing): "
            "pip install 'gcpo[video]'"
        ) from None


def tile(grid: list[list[np.ndarray]]) -> np.ndarray:
    """Rows of equally sized panels (H, W, 3) as one (rows H, columns W, 3) picture."""
    return np.concatenate([np.concatenate(row, axis=1) for row in grid], axis=0)


def _partial(path: Path) -> Path:
    """The name a file is written under until it is complete (its suffix kept for ffmpeg)."""
    return path.with_name(f".{path.stem}.partial{path.suffix}")


class VideoFiles:
    """An MP4 at ``fps`` with every frame, and a GIF with every ``gif_every``-th frame scaled to
    ``gif_width`` pixels wide (None: no GIF)."""

    def __init__(
        self, mp4: Path, fps: float, gif: Path | None, gif_every: int, gif_width: int | None
    ) -> None:
        import imageio.v2 as imageio

        self.mp4, self.gif, self.fps = mp4, gif, fps
        self.gif_every, self.gif_width = gif_every, gif_width
        mp4.parent.mkdir(parents=True, exist_ok=True)
        self._writer = imageio.get_writer(
            _partial(mp4),
            format="FFMPEG",
            mode="I",
            fps=fps,
            codec="libx264",
            pixelformat="yuv420p",
            quality=7,
            macro_block_size=2,  # the stage keeps every size even, so nothing is rescaled
            ffmpeg_log_level="error",
        )
        self._gif_frames: list[Image.Image] = []
        self.frames = 0

    def add(self, frame: np.ndarray) -> None:
        self._writer.append_data(frame)
        if self.gif is not None and self.frames % self.gif_every == 0:
            image = Image.fromarray(frame)
            if self.gif_width is not None and self.gif_width != image.width:
                height = round(image.height * self.gif_width / image.width)
                image = image.resize((self.gif_width, height), Image.Resampling.LANCZOS)
            self._gif_frames.append(image.quantize(colors=64, method=Image.Quantize.MEDIANCUT))
        self.frames += 1

    def close(self) -> list[Path]:
        """Finish both files and rename them into place; returns their paths."""
        self._writer.close()
        os.replace(_partial(self.mp4), self.mp4)
        written = [self.mp4]
        if self.gif is not None and self._gif_frames:
            first, *rest = self._gif_frames
            duration_ms = round(1000 * self.gif_every / self.fps)
            first.save(
                _partial(self.gif),
                save_all=True,
                append_images=rest,
                duration=duration_ms,
                loop=0,
                optimize=True,
            )
            os.replace(_partial(self.gif), self.gif)
            written.append(self.gif)
        return written

    def abort(self) -> None:
        """Stop and leave nothing behind (an error or Ctrl-C mid-render)."""
        try:
            self._writer.close()
        finally:
            for path in (self.mp4, self.gif):
                if path is not None:
                    _partial(path).unlink(missing_ok=True)

"""A streaming GIF encoder: frames go to disk as they come, with one global palette.

Neither Pillow's multi-frame save nor imageio's GIF writer (its Pillow plugin) streams:
both keep every frame until the file is closed, so memory would grow with the length
of the run. This writer quantises each frame to one palette (so colours do not flicker
from frame to frame), crops it to what changed and encodes it at once with Pillow's
``GifImagePlugin.getdata`` (LZW).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray


class GifWriter:
    """Streams a looping GIF: one global palette, each frame cropped to what changed.

    Pillow's own multi-frame save keeps every frame until the end; this writes them as
    they come (Pillow's ``GifImagePlugin.getdata`` encodes each frame's LZW data).
    """

    def __init__(self, out: Path, fps: float) -> None:
        from PIL import GifImagePlugin, Image

        self._image = Image
        self._getdata = GifImagePlugin.getdata
        self.out = out
        self.duration = max(20, round(100.0 / fps) * 10)  # GIF delays are in 1/100 s
        self.palette: Any = None
        self.previous: NDArray[np.uint8] | None = None
        self.fh: Any = None

    def set_palette(self, frame: NDArray[np.uint8]) -> None:
        img = self._image.fromarray(frame)
        self.palette = img.quantize(256, method=self._image.Quantize.FASTOCTREE)

    def add(self, frame: NDArray[np.uint8]) -> None:
        if self.palette is None:
            self.set_palette(frame)
        img = self._image.fromarray(frame).quantize(
            palette=self.palette, dither=self._image.Dither.NONE
        )
        index = np.asarray(img)
        if self.fh is None:
            self.fh = self.out.open("wb")
            colours = bytes(self.palette.getpalette()[: 3 * 256]).ljust(768, b"\0")
            h, w = index.shape
            self.fh.write(b"GIF89a" + _u16(w) + _u16(h) + bytes([0xF7, 0, 0]) + colours)
            self.fh.write(b"!\xff\x0bNETSCAPE2.0\x03\x01\x00\x00\x00")  # loop forever
            box = (0, 0, w, h)
        else:
            changed = index != self.previous
            rows = np.flatnonzero(changed.any(axis=1))
            cols = np.flatnonzero(changed.any(axis=0))
            if rows.size == 0:  # unchanged: one pixel keeps the frame's delay
                rows = cols = np.zeros(1, dtype=np.intp)
            box = (int(cols[0]), int(rows[0]), int(cols[-1]) + 1, int(rows[-1]) + 1)
        self.previous = index
        part = img.crop(box) if box != (0, 0, *index.shape[::-1]) else img
        for chunk in self._getdata(part, offset=box[:2], duration=self.duration):
            self.fh.write(chunk)

    def close(self) -> None:
        if self.fh is not None:
            self.fh.write(b";")
            self.fh.close()
            self.fh = None


def _u16(value: int) -> bytes:
    return int(value).to_bytes(2, "little")

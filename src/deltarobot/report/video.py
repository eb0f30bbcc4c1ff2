"""Video files of an animation: the format from the name, the mp4 writer.

mp4 needs the optional extra ``video`` (imageio with imageio-ffmpeg, whose wheel ships
ffmpeg); gif needs only Pillow (:mod:`deltarobot.report.gif`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import MissingExtraError, ScenarioError
from .gif import GifWriter

FORMATS = ("mp4", "gif")
VIDEO_EXTRA = "pip install 'deltarobot[video]'"


def resolve_format(fmt: str | None, out: str | Path | None) -> str:
    """The video format: ``fmt``, else the suffix of ``out``, else mp4; they must agree."""
    suffix = Path(out).suffix.lower().lstrip(".") if out is not None else ""
    if fmt is None:
        fmt = suffix if suffix in FORMATS else "mp4"
    fmt = fmt.lower()
    if fmt not in FORMATS:
        raise ScenarioError(f"format must be one of {', '.join(FORMATS)}, got {fmt!r}")
    if suffix and suffix != fmt:
        raise ScenarioError(f"output file {out} does not end in .{fmt} (format {fmt})")
    return fmt


class Mp4Writer:
    """Writes H.264 mp4 frame by frame through imageio-ffmpeg (its ffmpeg reads the frames
    from a pipe); the container is named, so any file name will do (a ``.part`` one)."""

    def __init__(self, out: Path, fps: float) -> None:
        try:
            import imageio_ffmpeg  # ships the ffmpeg binary
        except ImportError as exc:
            raise MissingExtraError(
                f"writing mp4 needs imageio and imageio-ffmpeg ({exc.name} is missing): "
                f"{VIDEO_EXTRA}"
            ) from None
        self._open = imageio_ffmpeg.write_frames
        self._out, self._fps = out, fps
        self._writer: Any = None

    def add(self, frame: NDArray[np.uint8]) -> None:
        if self._writer is None:
            h, w = frame.shape[:2]
            self._writer = self._open(
                str(self._out),
                (w, h),
                fps=self._fps,
                codec="libx264",
                pix_fmt_out="yuv420p",
                quality=7,
                macro_block_size=16,
                ffmpeg_log_level="error",
                # 2.5x less encoding time than the default "medium", same file size here
                output_params=["-preset", "veryfast", "-f", "mp4"],
            )
            self._writer.send(None)  # start ffmpeg
        self._writer.send(np.ascontiguousarray(frame))

    def close(self) -> None:
        if self._writer is not None:
            self._writer.close()
            self._writer = None


def open_writer(fmt: str, path: Path, fps: float) -> Mp4Writer | GifWriter:
    """A writer of ``fmt`` (one of :data:`FORMATS`) to ``path`` at ``fps`` frames per second."""
    return Mp4Writer(path, fps) if fmt == "mp4" else GifWriter(path, fps)

"""Video files of an animation: the format from the name, the mp4 and gif writers.

Both stream the frames into ffmpeg through imageio-ffmpeg (the optional extra ``video``,
whose wheel ships ffmpeg), so memory does not grow with the length of the run.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import MissingExtraError, ScenarioError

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


#: ffmpeg's filter for a gif: each frame's own 256-colour palette (``stats_mode=single``,
#: ``new=1``), so frames stream through without a pass over the whole video
GIF_FILTER = "split[a][b];[a]palettegen=stats_mode=single[p];[b][p]paletteuse=new=1:dither=none"
#: imageio-ffmpeg's ``write_frames`` options per format
_OPTIONS: dict[str, dict[str, Any]] = {
    # H.264, yuv420p; preset veryfast: 2.5x less encoding time than "medium", same size here
    "mp4": {
        "codec": "libx264",
        "pix_fmt_out": "yuv420p",
        "quality": 7,
        "macro_block_size": 16,
        "output_params": ["-preset", "veryfast", "-f", "mp4"],
    },
    # ffmpeg's gif encoder stores each frame as what changed since the last
    "gif": {
        "codec": "gif",
        "pix_fmt_out": "pal8",
        "quality": None,
        "macro_block_size": 1,
        "output_params": ["-vf", GIF_FILTER, "-loop", "0", "-f", "gif"],
    },
}


class VideoWriter:
    """Writes an mp4 (H.264) or a looping gif frame by frame through imageio-ffmpeg, whose
    ffmpeg reads the frames from a pipe, so memory does not grow with the video; the
    container is named, so any file name will do (a ``.part`` one). GIF delays are whole
    hundredths of a second.

    Raises
    ------
    MissingExtraError
        The ``video`` extra (imageio, imageio-ffmpeg) is not installed.
    """

    def __init__(self, fmt: str, out: Path, fps: float) -> None:
        try:
            import imageio_ffmpeg  # ships the ffmpeg binary
        except ImportError as exc:
            raise MissingExtraError(
                f"writing {fmt} needs imageio and imageio-ffmpeg ({exc.name} is missing): "
                f"{VIDEO_EXTRA}"
            ) from None
        self._open = imageio_ffmpeg.write_frames
        self._options = _OPTIONS[fmt]
        self._out, self._fps = out, fps
        self._writer: Any = None

    def add(self, frame: NDArray[np.uint8]) -> None:
        """Append one (H, W, 3) uint8 RGB frame (every frame of one size)."""
        if self._writer is None:
            h, w = frame.shape[:2]
            self._writer = self._open(
                str(self._out), (w, h), fps=self._fps, ffmpeg_log_level="error", **self._options
            )
            self._writer.send(None)  # start ffmpeg
        self._writer.send(np.ascontiguousarray(frame))

    def close(self) -> None:
        """Finish the file (nothing is written before the first frame)."""
        if self._writer is not None:
            self._writer.close()
            self._writer = None


def open_writer(fmt: str, path: Path, fps: float) -> VideoWriter:
    """A writer of ``fmt`` (one of :data:`FORMATS`) to ``path`` at ``fps`` frames per second."""
    return VideoWriter(fmt, path, fps)

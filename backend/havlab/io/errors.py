"""The one error type of havlab.io: malformed or unsupported input."""

from __future__ import annotations

from pathlib import Path


class RecordingError(ValueError):
    """A recording file that cannot be read.

    Attributes `file` (name of the file or stream), `line` (1-based line number in the file, or None) and
    `channel` (channel/column name, or None); `reason` is the bare description. `str(err)` is one sentence
    naming all of them, e.g. "Cannot read ride.csv (line 12, channel 'ax'): 'abc' is not a number.".
    """

    def __init__(self, reason: str, *, file: str | Path | None = None, line: int | None = None,
                 channel: str | None = None) -> None:
        self.reason = reason
        self.file = None if file is None else str(file)
        self.line = line
        self.channel = channel
        super().__init__(self._sentence())

    def _sentence(self) -> str:
        where = [f"line {self.line}"] if self.line is not None else []
        if self.channel is not None:
            where.append(f"channel {self.channel!r}")
        name = Path(self.file).name if self.file else "the recording"
        text = f"Cannot read {name}" + (f" ({', '.join(where)})" if where else "") + f": {self.reason}"
        return text if text.endswith((".", "?", "!")) else text + "."

"""The one atomic writer for result files (JSON, NPZ, PNG, HTML, TOML, text).

Every file goes through a temporary file in the target folder and an atomic rename, so a crash
never leaves a half-written result behind; the finished file has mode 0644 (readable by all, like
any file the user writes), not the 0600 of the temporary file. Formats are thin wrappers that
produce the bytes: `write_npz` (numpy arrays), `write_png` (a matplotlib figure); JSON goes
through `analysis.json_data.write_json`, which encodes and calls `write_text`.
"""
from __future__ import annotations

import io
import os
import tempfile
from pathlib import Path

FILE_MODE = 0o644


def write_bytes(path, data: bytes) -> Path:
    """Write `data` to `path` atomically (folders created as needed); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, FILE_MODE)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return path


def write_text(path, text: str) -> Path:
    """`text` as UTF-8, atomically (HTML, Markdown, TOML, JSON text)."""
    return write_bytes(path, text.encode("utf-8"))


def write_npz(path, compressed: bool = False, **arrays) -> Path:
    """Numpy arrays as an .npz archive, atomically (`compressed`: np.savez_compressed)."""
    import numpy as np

    buf = io.BytesIO()
    (np.savez_compressed if compressed else np.savez)(buf, **arrays)
    return write_bytes(path, buf.getvalue())


def write_png(fig, path, dpi: int = 110) -> Path:
    """A matplotlib figure as PNG, atomically."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return write_bytes(path, buf.getvalue())

"""What the Python API's tests share: the surf4 program they compare against, and a PNG decoder
of their own (so that an image is compared as the pixels of the file `surf4 render` wrote)."""

import json
import os
import struct
import subprocess
import threading
import time
import zlib

import numpy as np
import pytest


@pytest.fixture(scope="session")
def surf4_exe():
    exe = os.environ.get("SURF4_EXE")
    assert exe and os.path.exists(exe), "SURF4_EXE must name the surf4 program (ctest sets it)"
    return exe


@pytest.fixture
def cli(surf4_exe):
    """Runs `surf4 ARGS...`; returns its stdout, failing the test on a non-zero exit."""

    def run(*args):
        r = subprocess.run([surf4_exe, *map(str, args)], capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, f"surf4 {' '.join(map(str, args))}: exit {r.returncode}\n{r.stderr}"
        return r.stdout

    return run


@pytest.fixture
def cli_json(cli):
    return lambda *args: json.loads(cli(*args))


def _unfilter(raw, width, height, bpp):
    stride = width * bpp
    out = np.zeros((height, stride), dtype=np.uint8)
    prev = np.zeros(stride, dtype=np.int32)
    pos = 0
    for y in range(height):
        kind = raw[pos]
        line = np.frombuffer(raw, dtype=np.uint8, count=stride, offset=pos + 1).astype(np.int32)
        pos += 1 + stride
        cur = np.zeros(stride, dtype=np.int32)
        if kind == 0:
            cur = line
        elif kind == 1:
            cur = (np.cumsum(line.reshape(width, bpp), axis=0) & 0xFF).reshape(stride)
        elif kind == 2:
            cur = (line + prev) & 0xFF
        else:
            for i in range(stride):
                a = cur[i - bpp] if i >= bpp else 0
                b = prev[i]
                c = prev[i - bpp] if i >= bpp else 0
                if kind == 1:
                    pred = a
                elif kind == 3:
                    pred = (a + b) // 2
                elif kind == 4:
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                else:
                    raise ValueError(f"PNG filter type {kind}")
                cur[i] = (line[i] + pred) & 0xFF
        out[y] = cur
        prev = cur
    return out


def decode_png(data):
    """The pixels of an 8-bit RGB or RGBA PNG as an (H, W, 4) uint8 array (alpha 255 for RGB)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG file"
    pos, idat, header = 8, b"", None
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        elif kind == b"IEND":
            break
    width, height, depth, colour, _, _, interlace = header
    assert depth == 8 and colour in (2, 6) and interlace == 0, f"unsupported PNG {header}"
    bpp = 4 if colour == 6 else 3
    pixels = _unfilter(zlib.decompress(idat), width, height, bpp).reshape(height, width, bpp)
    if bpp == 3:
        pixels = np.concatenate([pixels, np.full((height, width, 1), 255, np.uint8)], axis=2)
    return pixels


@pytest.fixture
def read_png():
    def read(path):
        with open(path, "rb") as f:
            return decode_png(f.read())

    return read


@pytest.fixture
def run_beside_python():
    """Runs `work()` on another thread while this one keeps running Python; returns (its
    result, elapsed seconds, the longest gap between two turns of this thread's loop, the
    number of turns). With the GIL held by `work`, the gap would be the whole call."""

    def run(work):
        result = {}
        worker = threading.Thread(target=lambda: result.setdefault("value", work()))
        last = time.monotonic()
        worker.start()
        start, gap, ticks = last, 0.0, 0
        while worker.is_alive():
            now = time.monotonic()
            gap, last, ticks = max(gap, now - last), now, ticks + 1
        return result["value"], time.monotonic() - start, gap, ticks

    return run

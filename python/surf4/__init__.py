"""surf4: sample and render implicit surfaces S = F^-1(0) in R4 from Python.

    import surf4
    F = surf4.Map("y - 2*z*w, x - z^2 + w^2")
    values, jacobians = F.eval(points)            # (N, 4) -> (N, 2), (N, 2, 4)
    F.enclose([[0, 1]] * 4)                       # rigorous [lo, hi] per component
    ps = surf4.sample(F, depth=24)                # ps.points (N, 4), ps.frames (N, 2, 4): no copy
    img = surf4.render(ps, angles=(0, 30, 0, 20, 0, 0), size=(512, 512))   # (512, 512, 4) uint8

The keyword arguments of sample() and render() are the scene schema's fields (`surf4 render
--help`), with the same names (underscores for dashes) and defaults; render's image equals the
one `surf4 render` writes with the same options, pixel for pixel.
"""

import inspect as _inspect
import struct as _struct
import zlib as _zlib

import numpy as _np

from ._surf4 import Map, PointSet, Scene, presets
from . import _surf4

__all__ = ["Map", "PointSet", "Scene", "Image", "sample", "render", "presets", "png_bytes"]


class Image(_np.ndarray):
    """An (H, W, 4) RGBA image, rows from the top: a NumPy array that shows itself in Jupyter."""

    def _repr_png_(self):
        # A slice or a reduction of an image is an Image too, but not always a picture.
        if self.ndim != 3 or self.shape[2] != 4 or self.dtype.kind not in "uf":
            return None
        return png_bytes(self)


def png_bytes(image):
    """The PNG file (8-bit RGBA) of an (H, W, 4) array: uint8 as is, floats clipped to [0, 1]."""
    a = _np.asarray(image)
    if a.ndim != 3 or a.shape[2] != 4:
        raise ValueError(f"png_bytes needs an (H, W, 4) array, got shape {a.shape}")
    if a.dtype != _np.uint8:
        if a.dtype.kind != "f":
            raise ValueError(f"png_bytes needs uint8 or float pixels, got dtype {a.dtype}")
        a = _np.round(_np.clip(_np.nan_to_num(a), 0.0, 1.0) * 255.0).astype(_np.uint8)
    h, w = a.shape[:2]
    raw = b"".join(b"\x00" + a[y].tobytes() for y in range(h))

    def chunk(kind, data):
        return (_struct.pack(">I", len(data)) + kind + data +
                _struct.pack(">I", _zlib.crc32(kind + data) & 0xFFFFFFFF))

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", _struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)) +
            chunk(b"IDAT", _zlib.compress(raw, 6)) + chunk(b"IEND", b""))


def _signature(head, table, tail):
    params = list(head)
    params += [_inspect.Parameter(name, _inspect.Parameter.KEYWORD_ONLY, default=default)
               for name, default, *_ in table]
    params += list(tail)
    return _inspect.Signature(params)


def _options_doc(table):
    lines = []
    for name, default, help_text, type_name, limits in table:
        limit = f", {limits}" if limits else ""
        lines.append(f"    {name}={default!r}  ({type_name}{limit}): {help_text}")
    return "\n".join(lines)


_KW = _inspect.Parameter.KEYWORD_ONLY
_POS = _inspect.Parameter.POSITIONAL_OR_KEYWORD


def sample(map, **options):
    return _surf4._sample(map, **options)


def render(points=None, **options):
    return _surf4._render(points, **options).view(Image)


sample.__signature__ = _signature(
    [_inspect.Parameter("map", _POS)], _surf4._sample_fields(),
    [_inspect.Parameter("progress", _KW, default=None), _inspect.Parameter("certify", _KW, default=False)])
sample.__doc__ = f"""Samples S = F^-1(0) of `map` (a Map, or a str of expressions in x y z w) into a PointSet.

Runs outside the GIL on `threads` cores (0: all); `progress(fraction, stage)`, when given, is
called now and then on the calling thread (a tqdm bar, say), and Ctrl-C stops the sample with
KeyboardInterrupt. `certify=True` counts the leaves whose interval Jacobian certifies a graph
(stats["certified"]). The points equal `surf4 sample`'s with the same options. Options:

{_options_doc(_surf4._sample_fields())}
"""

render.__signature__ = _signature(
    [_inspect.Parameter("points", _POS, default=None)], _surf4._render_fields(),
    [_inspect.Parameter("hdr", _KW, default=False), _inspect.Parameter("gl_context", _KW, default="osmesa"),
     _inspect.Parameter("progress", _KW, default=None)])
render.__doc__ = f"""Renders S into an (H, W, 4) image, rows from the top: uint8 RGBA, or float32 with hdr=True.

`points` is a PointSet (from sample(), load() or arrays), a Map (sampled first with the
sampling options), a point file's path, or None (then f=, preset= or points= names the
surface). It is the pipeline of `surf4 render`, so the image equals the PNG that `surf4
render` writes with the same options, pixel for pixel. Unknown option names raise TypeError;
bad values ValueError. Options (every `surf4 render` option; `size` for --size WxH):

{_options_doc(_surf4._render_fields())}
"""


def _point_set_png(self, size=(384, 384)):
    if self.dim != 4 or self.tangent_dim != 2 or len(self) == 0:
        return None
    return png_bytes(render(self, size=size))


PointSet._repr_png_ = _point_set_png

_scene_render = Scene.render


def _render_scene(self, hdr=False, progress=None, gl_context="osmesa"):
    return _scene_render(self, hdr=hdr, progress=progress, gl_context=gl_context).view(Image)


_render_scene.__doc__ = _scene_render.__doc__
Scene.render = _render_scene

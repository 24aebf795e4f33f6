"""surf4.render and surf4.Scene: the image equals the PNG `surf4 render` writes, pixel for pixel;
every render option is a keyword argument with the CLI's default; scene files; bad input."""

import inspect
import re
import subprocess

import numpy as np
import pytest

import surf4
from conftest import decode_png

SMALL = ["--depth", "16", "--size", "96x80"]


def cli_render(cli, read_png, tmp_path, *args):
    out = tmp_path / "cli.png"
    cli("render", *args, "-o", out)
    return read_png(out)


@pytest.mark.parametrize("args, kwargs", [
    ([], {}),
    (["--splat", "point", "--composite", "over", "--colormap", "viridis", "--angles", "10,20,30,40,50,60"],
     dict(splat="point", composite="over", colormap="viridis", angles=(10, 20, 30, 40, 50, 60))),
    (["--transfer", "sqrt(x^2 + z^2)", "--range", "0,2", "--ambient", "0.3", "--specular", "4", "--silhouette", "8",
      "--boundary", "5", "--boundary-distance", "box", "--background", "0.2,0.1,0,1", "--scale", "0.8",
      "--center", "0.1,0,0,0.2"],
     dict(transfer="sqrt(x^2 + z^2)", range=(0, 2), ambient=0.3, specular=4, silhouette=8, boundary=5,
          boundary_distance="box", background=(0.2, 0.1, 0, 1), scale=0.8, center=(0.1, 0, 0, 0.2))),
    (["--composite", "add", "--exposure", "2", "--refine", "1", "--seed", "9"],
     dict(composite="add", exposure=2, refine=1, seed=9)),
])
def test_render_equals_the_cli_pixel_for_pixel(cli, read_png, tmp_path, args, kwargs):
    ref = cli_render(cli, read_png, tmp_path, "--preset", "b", *SMALL, *args)
    img = surf4.render(preset="b", depth=16, size=(96, 80), **kwargs)
    assert isinstance(img, surf4.Image) and img.shape == (80, 96, 4) and img.dtype == np.uint8
    assert np.count_nonzero(img[..., :3]) > 500  # not an empty picture
    np.testing.assert_array_equal(np.asarray(img), ref)


def test_render_of_a_sample_and_of_a_map_equal_the_cli(cli, read_png, tmp_path):
    ref = cli_render(cli, read_png, tmp_path, "--f", "x^2 + y^2 - 1, z^2 + w^2 - 1", *SMALL)
    F = surf4.Map("x^2 + y^2 - 1, z^2 + w^2 - 1")
    np.testing.assert_array_equal(surf4.render(surf4.sample(F, depth=16), size=(96, 80)), ref)
    np.testing.assert_array_equal(surf4.render(F, depth=16, size=(96, 80)), ref)


def test_render_of_a_point_file_equals_the_cli(cli, read_png, tmp_path):
    points = tmp_path / "c.ply"
    cli("sample", "--preset", "c", "--depth", "16", "-o", points)
    ref = cli_render(cli, read_png, tmp_path, "--points", points, "--size", "96x80")
    np.testing.assert_array_equal(surf4.render(points, size=(96, 80)), ref)
    np.testing.assert_array_equal(surf4.render(surf4.PointSet.load(points), size=(96, 80)), ref)
    # From arrays, the set has no map either: the same picture (the box boundary distance).
    ps = surf4.PointSet.load(points)
    np.testing.assert_array_equal(surf4.render(surf4.PointSet(ps.points, ps.frames), size=(96, 80)), ref)


def test_hdr_is_float_and_matches_the_8_bit_image():
    img8 = surf4.render(preset="d", depth=14, size=(64, 64))
    hdr = surf4.render(preset="d", depth=14, size=(64, 64), hdr=True)
    assert hdr.dtype == np.float32 and hdr.shape == (64, 64, 4)
    assert np.abs(np.round(np.clip(hdr, 0, 1) * 255) - img8).max() <= 1


def test_render_signature_has_the_documented_defaults():
    params = inspect.signature(surf4.render).parameters
    assert list(params)[0] == "points" and params["points"].default is None
    expected = dict(angles=(0,) * 6, size=(1024, 1024), scale=None, center=None, transfer="atan2(y, x)",
                    colormap="twilight", range=None, ambient=0.15, specular=2, silhouette=2, boundary=2,
                    boundary_distance="embree", point_size=1, backend="raster", hdr=False, domain=(-2, 2))
    assert {name: params[name].default for name in expected} == expected
    assert all(p.kind == inspect.Parameter.KEYWORD_ONLY for name, p in params.items() if name != "points")


def test_every_cli_render_option_is_a_keyword_with_the_cli_default(surf4_exe):
    help_text = subprocess.run([surf4_exe, "render", "--help"], capture_output=True, text=True, check=True).stdout
    params = inspect.signature(surf4.render).parameters
    # The command's own options (its files and its report), not the picture's.
    not_keywords = {"help", "output", "stats", "scene", "save_scene", "points", "export_3d", "export_3d_depth"}
    found = 0
    for line in help_text.splitlines():
        m = re.match(r"\s+--([a-z0-9-]+)(?: (\S+))?", line)
        if not m or m.group(1).replace("-", "_") in not_keywords:
            continue
        name = m.group(1).replace("-", "_")
        found += 1
        assert name in params, f"--{m.group(1)} has no keyword argument"
        value = params[name].default
        if not m.group(2) or "=" not in m.group(2):
            continue  # no default shown: an unset optional, a flag or a text without one
        if name == "size":
            shown = "x".join(map(str, value))
        elif isinstance(value, tuple):
            shown = ",".join(f"{v:g}" for v in value)
        elif isinstance(value, bool):
            shown = "true" if value else "false"
        elif isinstance(value, float):
            shown = f"{value:g}"
        else:
            shown = str(value)
        assert "=" + shown in line, f"--{m.group(1)}: Python's default {value!r}, the CLI's: {line.strip()}"
    assert found >= 25
    assert "progress" in params and "hdr" in params


def test_unknown_and_bad_options():
    with pytest.raises(TypeError) as e:
        surf4.render(preset="a", colourmap="viridis")
    msg = str(e.value)
    assert "colourmap" in msg and "colormap" in msg and ", size," in msg and "hdr" in msg
    with pytest.raises(ValueError, match="colormap"):
        surf4.render(preset="a", depth=10, colormap="rainbow")
    with pytest.raises(ValueError, match=r"column 4[\s\S]*\n     \^"):
        surf4.render(preset="a", depth=10, transfer="x +* y")
    with pytest.raises(ValueError, match="size"):
        surf4.render(preset="a", depth=10, size=(0, 10))
    with pytest.raises(ValueError, match="size"):
        surf4.render(preset="a", depth=10, size=64)
    with pytest.raises(ValueError, match="composite"):
        surf4.render(preset="a", depth=10, composite="sum")
    with pytest.raises(ValueError, match="angles"):
        surf4.render(preset="a", depth=10, angles=(1, 2))
    with pytest.raises(ValueError, match="one way"):
        surf4.render(surf4.Map.preset("a"), preset="b")
    with pytest.raises(ValueError, match="exactly one way"):
        surf4.render()
    with pytest.raises(ValueError, match="two tangent vectors"):
        surf4.render(surf4.PointSet(np.zeros((3, 3))))
    with pytest.raises(FileNotFoundError):
        surf4.render("no-such-file.ply")
    # The keywords beside the schema's: clear errors of their own, never a failed cast.
    with pytest.raises(ValueError, match=r"hdr='no': expected True or False"):
        surf4.render(preset="a", depth=8, size=(8, 8), hdr="no")
    with pytest.raises(ValueError, match=r"gl_context=3: expected a str"):
        surf4.render(preset="a", depth=8, size=(8, 8), gl_context=3)
    with pytest.raises(TypeError, match=r"points must be a surf4.PointSet, a surf4.Map, a point file's path or None"):
        surf4.render(np.zeros((3, 4)))


def test_images_and_point_sets_show_themselves_as_png():
    img = surf4.render(preset="a", depth=12, size=(48, 40))
    np.testing.assert_array_equal(decode_png(img._repr_png_()), img)
    assert img[..., :3]._repr_png_() is None
    ps = surf4.sample(surf4.Map.preset("a"), depth=12)
    shown = decode_png(ps._repr_png_())
    assert shown.shape == (384, 384, 4) and np.count_nonzero(shown[..., :3]) > 0
    # A scene's image is an Image too, 8-bit or HDR.
    scene = surf4.Scene(preset="a", depth=12, size=(40, 32))
    eight, hdr = scene.render(), scene.render(hdr=True)
    assert isinstance(eight, surf4.Image) and isinstance(hdr, surf4.Image)
    assert eight.shape == hdr.shape == (32, 40, 4) and hdr.dtype == np.float32
    np.testing.assert_array_equal(decode_png(eight._repr_png_()), eight)
    assert decode_png(hdr._repr_png_()).shape == (32, 40, 4)


def test_scene_round_trip_and_render(cli, read_png, tmp_path):
    s = surf4.Scene(preset="b", depth=16, size=(96, 80), colormap="magma", angles=(0, 30, 0, 20, 0, 0))
    assert s.colormap == "magma" and s.size == (96, 80) and s.depth == 16 and s.scale is None
    s.scale = 0.9
    s.transfer = "z"
    path = tmp_path / "b.toml"
    s.save(path)
    back = surf4.Scene.load(path)
    assert back == s and back.to_dict() == s.to_dict()
    assert back != s.replace(depth=15) and s != "a scene"
    ref = cli_render(cli, read_png, tmp_path, "--scene", path)
    np.testing.assert_array_equal(back.render(), ref)
    # A scene the CLI saved reads back to the same picture.
    saved = tmp_path / "cli.toml"
    cli("render", "--preset", "a", *SMALL, "--splat", "point", "-o", tmp_path / "a.png", "--save-scene", saved)
    np.testing.assert_array_equal(surf4.Scene.load(saved).render(), read_png(tmp_path / "a.png"))
    assert "splat='point'" in repr(surf4.Scene.load(saved))


def test_scene_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        surf4.Scene.load(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[view]\nzoom = 2\n")
    with pytest.raises(ValueError, match="zoom"):
        surf4.Scene.load(bad)
    with pytest.raises(TypeError, match="unexpected keyword argument 'zoom'"):
        surf4.Scene(zoom=2)
    s = surf4.Scene()
    with pytest.raises(ValueError, match="depth"):
        s.depth = "deep"
    with pytest.raises(OSError):
        s.save(tmp_path / "no" / "such" / "s.toml")

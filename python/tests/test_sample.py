"""surf4.sample and surf4.PointSet: the points of `surf4 sample`, the NumPy views of the C++
storage (no copy), point files, progress, Ctrl-C, the GIL released, and bad input."""

import gc
import os
import signal
import threading
import time

import numpy as np
import pytest

import surf4


def test_sample_equals_the_cli(cli, tmp_path):
    out = tmp_path / "a.ply"
    cli("sample", "--preset", "a", "--depth", "16", "--refine", "1", "--seed", "3", "-o", out)
    ref = surf4.PointSet.load(out)
    ps = surf4.sample(surf4.Map.preset("a"), depth=16, refine=1, seed=3)
    assert len(ps) == len(ref) > 1000
    np.testing.assert_array_equal(ps.points, ref.points)
    np.testing.assert_array_equal(ps.frames, ref.frames)
    assert ps.leaf_diagonal == ref.leaf_diagonal


def test_sample_options_equal_the_cli(cli, tmp_path):
    f = "x^2 + y^2 - 1, z^2 + w^2 - 1"
    out = tmp_path / "d.csv"
    cli("sample", "--f", f, "--depth", "14", "--refine", "2", "--refine-keep", "--projector", "paper",
        "--domain", "-1.5,1.5,-1.5,1.5,-2,2,-2,2", "-o", out)
    ref = surf4.PointSet.load(out)
    ps = surf4.sample(f, depth=14, refine=2, refine_keep=True, projector="paper",
                      domain=(-1.5, 1.5, -1.5, 1.5, -2, 2, -2, 2), threads=1)
    np.testing.assert_array_equal(ps.points, ref.points)
    np.testing.assert_array_equal(ps.frames, ref.frames)


def test_stats_have_the_cli_keys(cli_json, tmp_path):
    ref = cli_json("sample", "--preset", "d", "--depth", "12", "-o", tmp_path / "d.ply", "--stats")
    ps = surf4.sample(surf4.Map.preset("d"), depth=12)
    # The sampler's keys; the process's own (its start, OpenImageIO's load, the write, the
    # wall time) are the command's, not the sample's.
    process_keys = {"ms_setup", "ms_load", "ms_write"}
    assert set(ps.stats) == set(ref) - process_keys
    for key in ("leaves", "seeds", "points"):
        assert ps.stats[key] == ref[key]
    assert ps.stats["points"] == len(ps) and len(ps.stats["ms_refine"]) == 2
    assert surf4.sample("x - z, y - w", depth=8, certify=True).stats["certified"] > 0


def test_points_and_frames_are_views_of_the_cpp_storage():
    ps = surf4.sample(surf4.Map.preset("a"), depth=14)
    pts, frames = ps.points, ps.frames
    assert pts.shape == (len(ps), 4) and frames.shape == (len(ps), 2, 4)
    assert pts.dtype == np.float32 and frames.dtype == np.float32
    # No copy: the arrays are views whose base is the PointSet itself, over one buffer of
    # 12 floats a point (x y z w, then the two tangent vectors).
    assert pts.base is ps and frames.base is ps
    assert not pts.flags.owndata and not frames.flags.owndata
    assert pts.strides == (48, 4) and frames.strides == (48, 16, 4)
    start = pts.__array_interface__["data"][0]
    assert frames.__array_interface__["data"][0] == start + 16
    assert ps.points.__array_interface__["data"][0] == start  # every access, the same storage
    # Frames are orthonormal.
    gram = np.einsum("nij,nkj->nik", frames.astype(np.float64), frames.astype(np.float64))
    np.testing.assert_allclose(gram, np.broadcast_to(np.eye(2), gram.shape), atol=1e-5)
    # The views keep the set alive.
    copy = np.array(pts)
    del ps, frames
    gc.collect()
    np.testing.assert_array_equal(pts, copy)


def test_point_set_from_arrays_and_files(tmp_path):
    ps = surf4.sample(surf4.Map.preset("d"), depth=12)
    made = surf4.PointSet(ps.points, ps.frames)
    np.testing.assert_array_equal(made.points, ps.points)
    np.testing.assert_array_equal(made.frames, ps.frames)
    for name in ("d.ply", "d.csv"):
        made.save(tmp_path / name)
        back = surf4.PointSet.load(str(tmp_path / name))
        np.testing.assert_array_equal(back.points, ps.points)
        np.testing.assert_array_equal(back.frames, ps.frames)
    bare = surf4.PointSet(np.zeros((3, 3)))
    assert (bare.dim, bare.tangent_dim, bare.frames.shape) == (3, 0, (3, 0, 3))
    with_radius = surf4.PointSet(ps.points[:4], ps.frames[:4], radius=[0.1, 0.2, 0.3, 0.4])
    np.testing.assert_allclose(with_radius.radius, [0.1, 0.2, 0.3, 0.4], rtol=1e-7)
    assert ps.radius is None


def test_point_set_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        surf4.PointSet.load(tmp_path / "missing.ply")
    bad = tmp_path / "bad.ply"
    bad.write_bytes(b"not a ply file\n")
    with pytest.raises(ValueError, match="bad.ply"):
        surf4.PointSet.load(bad)
    ps = surf4.PointSet(np.zeros((2, 4)), np.zeros((2, 2, 4)))
    with pytest.raises(OSError):
        ps.save(tmp_path / "no" / "such" / "folder" / "p.ply")
    with pytest.raises(ValueError):
        ps.save(tmp_path / "p.txt")
    assert not (tmp_path / "p.txt").exists()
    with pytest.raises(ValueError, match=r"shape \(N, n\)"):
        surf4.PointSet(np.zeros(4))
    with pytest.raises(ValueError, match=r"frames must have shape \(N, k, n\) = \(2, k, 4\)"):
        surf4.PointSet(np.zeros((2, 4)), np.zeros((3, 2, 4)))
    with pytest.raises(ValueError, match="real numbers"):
        surf4.PointSet(np.array([["a"] * 4]))
    with pytest.raises(ValueError, match="radius"):
        surf4.PointSet(np.zeros((2, 4)), np.zeros((2, 2, 4)), radius=[1, -1])


def test_sample_signature_is_the_documented_one():
    import inspect
    params = inspect.signature(surf4.sample).parameters
    assert list(params)[0] == "map"
    expected = dict(depth=28, refine=2, domain=(-2, 2), seed=1, threads=0, projector="newton",
                    refine_keep=False, progress=None)
    assert {name: params[name].default for name in expected} == expected
    assert all(params[name].kind == inspect.Parameter.KEYWORD_ONLY for name in expected)


def test_bad_options():
    a = surf4.Map.preset("a")
    with pytest.raises(TypeError) as e:
        surf4.sample(a, dpeth=3)
    assert "dpeth" in str(e.value)
    for name in ("depth", "refine", "refine_keep", "projector", "seed", "domain", "threads", "progress"):
        assert name in str(e.value)
    with pytest.raises(ValueError, match="depth"):
        surf4.sample(a, depth=61)
    with pytest.raises(ValueError, match="depth"):
        surf4.sample(a, depth="12")
    with pytest.raises(ValueError, match="newton or paper"):
        surf4.sample(a, projector="gauss")
    with pytest.raises(ValueError, match="domain"):
        surf4.sample(a, domain=(1, 0))
    with pytest.raises(ValueError, match="domain"):
        surf4.sample(a, domain=(0, 1, 2))
    with pytest.raises(TypeError, match="surf4.Map or a str"):
        surf4.sample(3)
    with pytest.raises(TypeError, match="callable"):
        surf4.sample(a, depth=4, progress=3)
    with pytest.raises(ValueError, match=r"certify='yes': expected True or False"):
        surf4.sample(a, depth=4, certify="yes")


def test_progress_reports_fractions_and_stages():
    seen = []
    surf4.sample(surf4.Map.preset("a"), depth=16, progress=lambda f, stage: seen.append((f, stage)))
    fractions = [f for f, _ in seen]
    assert fractions == sorted(fractions) and fractions[-1] == pytest.approx(1.0)
    assert {s for _, s in seen} >= {"explore", "refine"}  # seeding runs inside refine's passes

    def stop(fraction, stage):
        raise RuntimeError("stopped by the callback")

    with pytest.raises(RuntimeError, match="stopped by the callback"):
        surf4.sample(surf4.Map.preset("a"), depth=16, progress=stop)


# A sample that takes seconds on one core and little memory (preset f with the paper's projector:
# 2.7 M points, 130 MB).
LONG = dict(depth=28, refine=2, projector="paper", threads=1)


def test_ctrl_c_stops_a_long_sample_within_a_second():
    sent = []
    main = threading.get_ident()

    def interrupt():
        # The sampling thread's CPU time too: on a machine with more runnable threads than
        # cores, a second of wall time may hold only a fraction of a second of its work.
        sent.append((time.monotonic(), time.clock_gettime(time.pthread_getcpuclockid(main))))
        os.kill(os.getpid(), signal.SIGINT)

    # Python's own Ctrl-C handler, also where the test runner was started with SIGINT ignored
    # (a background job).
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.5, interrupt)
    try:
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            surf4.sample(surf4.Map.preset("f"), **LONG)
        stopped, stopped_cpu = time.monotonic(), time.thread_time()
    finally:
        timer.join()
        signal.signal(signal.SIGINT, previous)
    assert sent, "the sample ended before the interrupt: make LONG longer"
    # With threads=1 the sample runs on this thread: the work it did after the signal.
    assert stopped_cpu - sent[0][1] < 1.0
    if os.getloadavg()[0] < (os.cpu_count() or 1):
        assert stopped - sent[0][0] < 1.0
    # The library is usable after the interrupt.
    assert len(surf4.sample(surf4.Map.preset("a"), depth=12)) > 0


def test_sample_runs_outside_the_gil(run_beside_python):
    # While a sample runs in another thread, this thread keeps running Python: with the GIL
    # held, it would stall for the whole sample.
    ps, elapsed, gap, ticks = run_beside_python(lambda: surf4.sample(surf4.Map.preset("f"), threads=1))
    assert len(ps) > 0
    assert elapsed > 0.2, "the sample was too short to tell"
    assert gap < max(0.05, elapsed / 4), (gap, elapsed)
    assert ticks > 1000


def test_two_samples_in_threads_take_the_time_of_one():
    if (os.cpu_count() or 1) < 2 or os.getloadavg()[0] > 1.0:
        pytest.skip("needs two idle cores (load %.1f)" % os.getloadavg()[0])
    a = surf4.Map.preset("a")

    def one():
        surf4.sample(a, depth=28, threads=1)

    t0 = time.perf_counter()
    one()
    single = time.perf_counter() - t0
    threads = [threading.Thread(target=one) for _ in range(2)]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    both = time.perf_counter() - t0
    assert both < 1.5 * single, (both, single)

"""surf4.Map: values and Jacobians against `surf4 eval`, enclosures against `surf4 eval --box` and
against the values at random points inside the box, and the errors of bad input."""

import numpy as np
import pytest

import surf4

TRANSCENDENTAL = "sin(x)*exp(y) - z*w, cos(w)*x + y^2 - atan2(z, 1 + x^2)"


def json_float(v):
    return float(v)  # "inf", "-inf" and "nan" are strings in surf4's JSON; float() reads them all


def test_eval_equals_the_cli_bit_for_bit(cli_json):
    F = surf4.Map(TRANSCENDENTAL)
    rng = np.random.default_rng(7)
    P = rng.uniform(-2, 2, (5, 4))
    values, jac = F.eval(P)
    assert values.shape == (5, 2) and jac.shape == (5, 2, 4)
    assert values.dtype == np.float64 and jac.dtype == np.float64
    for i, p in enumerate(P):
        out = cli_json("eval", "--f", TRANSCENDENTAL, "--at", ",".join(repr(float(c)) for c in p), "--json")
        assert values[i].tolist() == [json_float(v) for v in out["F"]]
        assert jac[i].tolist() == [[json_float(v) for v in row] for row in out["J"]]


def test_eval_jacobian_of_preset_a_is_exact():
    F = surf4.Map.preset("a")  # y - 2zw, x - z^2 + w^2
    P = np.random.default_rng(1).uniform(-2, 2, (1000, 4))
    x, y, z, w = P.T
    values, jac = F.eval(P)
    np.testing.assert_array_equal(values[:, 0], y - 2 * z * w)
    np.testing.assert_allclose(values[:, 1], x - z**2 + w**2, rtol=0, atol=1e-14)
    zero, one = np.zeros_like(x), np.ones_like(x)
    expected = np.stack([np.stack([zero, one, -2 * w, -2 * z], 1), np.stack([one, zero, -2 * z, 2 * w], 1)], 1)
    np.testing.assert_array_equal(jac, expected)


def test_eval_is_the_same_for_any_thread_count_and_batch_remainder():
    F = surf4.Map(TRANSCENDENTAL)
    P = np.random.default_rng(3).uniform(-2, 2, (256 * 37 + 5, 4))
    v1, j1 = F.eval(P, threads=1)
    v0, j0 = F.eval(P)
    np.testing.assert_array_equal(v0, v1)
    np.testing.assert_array_equal(j0, j1)
    # One point, as (n,), and the rows of a list.
    v, j = F.eval(P[17])
    assert v.shape == (2,) and j.shape == (2, 4)
    np.testing.assert_array_equal(v, v1[17])
    np.testing.assert_array_equal(F.eval(P[:3].tolist())[0], v1[:3])
    # A strided (non-contiguous) float32 view reads the same points.
    P32 = np.asarray(P[::2], dtype=np.float32)
    np.testing.assert_array_equal(F.eval(P32)[0], F.eval(P32.astype(np.float64))[0])


def test_eval_into_given_arrays():
    F = surf4.Map(TRANSCENDENTAL)
    P = np.random.default_rng(5).uniform(-2, 2, (300, 4))
    out = (np.empty((300, 2)), np.empty((300, 2, 4)))
    v, j = F.eval(P, out=out)
    assert v is out[0] and j is out[1]
    ref = F.eval(P)
    np.testing.assert_array_equal(v, ref[0])
    np.testing.assert_array_equal(j, ref[1])
    with pytest.raises(ValueError, match=r"J must be a writable, aligned, C-contiguous float64 array of shape \(300, 2, 4\)"):
        F.eval(P, out=(out[0], np.empty((300, 2, 4), dtype=np.float32)))
    with pytest.raises(ValueError, match=r"F must be .* shape \(300, 2\)"):
        F.eval(P, out=(np.empty((2, 300)), out[1]))
    with pytest.raises(ValueError, match="tuple"):
        F.eval(P, out=out[0])


def unaligned(a):
    """A copy of `a` whose data starts one byte past an aligned address (NumPy's flags say so)."""
    buf = np.zeros(a.nbytes + 1, dtype=np.uint8)
    out = np.frombuffer(buf.data, dtype=a.dtype, count=a.size, offset=1).reshape(a.shape)
    out[...] = a
    assert not out.flags.aligned and out.flags.c_contiguous
    return out


def test_eval_reads_a_float64_array_in_place_and_converts_the_rest():
    import tracemalloc
    F = surf4.Map.preset("a")
    P = np.random.default_rng(9).uniform(-2, 2, (200_000, 4))  # 6.4 MB
    out = (np.empty((len(P), 2)), np.empty((len(P), 2, 4)))
    ref = F.eval(P)

    def peak_of(points):
        tracemalloc.start()
        try:
            F.eval(points, out=out)
            return tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()

    # NumPy reports its arrays to tracemalloc: a converted copy of P would show as P's size.
    assert peak_of(P) < P.nbytes / 10
    assert peak_of(P.astype(np.float32)) >= P.nbytes
    # An unaligned array is copied before it is read, and reads the same values.
    odd = unaligned(P)
    assert peak_of(odd) >= P.nbytes
    np.testing.assert_array_equal(out[0], ref[0])
    np.testing.assert_array_equal(out[1], ref[1])


def test_large_results_are_blocks_owned_by_the_arrays_and_never_shared():
    F = surf4.Map(TRANSCENDENTAL)
    # 2^18 + 77 points: 21 MB of results, on huge-page blocks and written with streaming
    # stores; the reference is evaluated in small pieces (ordinary arrays, ordinary stores).
    P = np.random.default_rng(13).uniform(-2, 2, (2**18 + 77, 4))
    pieces = [F.eval(P[i:i + 10_000], threads=1) for i in range(0, len(P), 10_000)]
    ref_v = np.concatenate([v for v, _ in pieces])
    ref_j = np.concatenate([j for _, j in pieces])
    assert pieces[0][1].base is None  # a small result is NumPy's own array
    v1, j1 = F.eval(P)
    # The array's base is what owns its memory (not a copy of some C++ buffer).
    assert v1.base is not None and j1.base is not None and not j1.flags.owndata
    assert j1.flags.c_contiguous and j1.flags.aligned and j1.flags.writeable
    np.testing.assert_array_equal(v1, ref_v)
    np.testing.assert_array_equal(j1, ref_j)
    # A freed result's block is reused, but never while an array still holds it.
    v2, j2 = F.eval(P[::-1].copy(), threads=1)
    assert not np.shares_memory(j1, j2) and not np.shares_memory(v1, v2)
    np.testing.assert_array_equal(j1, ref_j)
    np.testing.assert_array_equal(j2, ref_j[::-1])
    del v2, j2
    v3, j3 = F.eval(P)
    np.testing.assert_array_equal(j3, ref_j)
    np.testing.assert_array_equal(v1, ref_v)
    # Into given arrays, aligned at 8 but not 16 bytes (the streaming stores' first element).
    buf = np.zeros(len(P) * 8 + 1)
    j_out = buf[1:].reshape(len(P), 2, 4)
    assert j_out.ctypes.data % 16 == 8
    v4, j4 = F.eval(P, out=(np.empty((len(P), 2)), j_out))
    assert j4 is j_out and buf[0] == 0
    np.testing.assert_array_equal(j4, ref_j)


def test_eval_refuses_unaligned_or_read_only_out_arrays():
    F = surf4.Map.preset("a")
    P = np.zeros((10, 4))
    v = np.empty((10, 2))
    with pytest.raises(ValueError, match="unaligned"):
        F.eval(P, out=(v, unaligned(np.empty((10, 2, 4)))))
    j = np.empty((10, 2, 4))
    j.flags.writeable = False
    with pytest.raises(ValueError, match="read-only"):
        F.eval(P, out=(v, j))
    with pytest.raises(ValueError, match="not C-contiguous"):
        F.eval(P, out=(np.empty((2, 10)).T, np.empty((10, 2, 4))))


def test_eval_runs_outside_the_gil(run_beside_python):
    # While one long eval runs in another thread, this thread keeps running Python: with the
    # GIL held, it would stall for the whole call.
    terms = " + ".join(f"sin({k}*x + y)*cosh(z/{k}) - atan2(w, {k} + x^2)" for k in range(1, 9))
    F = surf4.Map(terms + ", " + terms.replace("sin", "cos"))
    P = np.random.default_rng(2).uniform(-2, 2, (250_000, 4))
    (values, _), elapsed, gap, ticks = run_beside_python(lambda: F.eval(P, threads=1))
    assert values.shape == (len(P), 2)
    assert elapsed > 0.1, "the eval was too short to tell"
    assert gap < max(0.05, elapsed / 4), (gap, elapsed)
    assert ticks > 1000


def test_eval_other_dimensions_and_nan_outside_the_domain():
    F = surf4.Map("x1^2 + x2^2 + x3^2 - 1", vars=3)
    assert (F.n, F.m) == (3, 1)
    v, j = F.eval([[1, 2, 3]])
    assert v.tolist() == [[13.0]] and j.tolist() == [[[2.0, 4.0, 6.0]]]
    v, _ = surf4.Map("sqrt(x), y").eval([[-1, 0, 0, 0]])
    assert np.isnan(v[0, 0]) and v[0, 1] == 0


def test_enclose_equals_the_cli(cli_json):
    F = surf4.Map(TRANSCENDENTAL)
    box = [[0, 1], [-0.5, 0.25], [1, 2], [-2, -1]]
    enc, jenc = F.enclose(box, jacobian=True)
    assert enc.shape == (2, 2) and jenc.shape == (2, 4, 2)
    out = cli_json("eval", "--f", TRANSCENDENTAL, "--box", ",".join(str(v) for b in box for v in b), "--json")
    assert enc.tolist() == [[json_float(a), json_float(b)] for a, b in out["F"]]
    assert jenc.tolist() == [[[json_float(a), json_float(b)] for a, b in row] for row in out["J"]]
    np.testing.assert_array_equal(F.enclose(box), enc)


def test_enclosures_contain_every_sampled_value():
    F = surf4.Map(TRANSCENDENTAL)
    rng = np.random.default_rng(11)
    lo = rng.uniform(-2, 1.5, (200, 4))
    boxes = np.stack([lo, lo + rng.uniform(0, 0.5, (200, 4))], axis=2)  # (B, n, 2)
    enc, jenc = F.enclose(boxes, jacobian=True)
    assert enc.shape == (200, 2, 2) and jenc.shape == (200, 2, 4, 2)
    for b in range(len(boxes)):
        t = rng.uniform(size=(64, 4))
        P = boxes[b, :, 0] + t * (boxes[b, :, 1] - boxes[b, :, 0])
        P = np.vstack([P, boxes[b, :, 0], boxes[b, :, 1]])  # the corners too
        v, j = F.eval(P)
        assert np.all(enc[b, :, 0] <= v) and np.all(v <= enc[b, :, 1]), b
        assert np.all(jenc[b, ..., 0] <= j) and np.all(j <= jenc[b, ..., 1]), b


def test_enclosure_outside_the_natural_domain_is_empty():
    enc = surf4.Map("sqrt(x), y").enclose([[-2, -1], [0, 1], [0, 1], [0, 1]])
    assert enc[0, 0] == np.inf and enc[0, 1] == -np.inf
    assert enc[1].tolist() == [0.0, 1.0]


def test_parse_errors_are_value_errors_with_column_and_caret():
    with pytest.raises(ValueError) as e:
        surf4.Map("2x + y, z")
    msg = str(e.value)
    assert "column 2" in msg and "2*x" in msg and "\n   ^" in msg


def test_presets_and_complex_input():
    assert set(surf4.presets()) >= {"a", "b", "cos", "fig1"}
    assert surf4.Map.preset("cos").text == surf4.presets()["cos"]
    with pytest.raises(ValueError, match="unknown preset 'zz'"):
        surf4.Map.preset("zz")


def test_complex_input_is_the_real_form():
    # Preset a's complex form (u - v^2) computes the hand-written real map (y - 2zw,
    # x - z^2 + w^2) with its components in the order (Re G, Im G): same values and Jacobians.
    g = surf4.Map.complex("u - v^2")
    assert (g.n, g.m) == (4, 2) and "complex" in repr(g)
    P = np.random.default_rng(3).uniform(-2, 2, size=(1000, 4))
    F, J = g.eval(P)
    Fa, Ja = surf4.Map.preset("a").eval(P)
    np.testing.assert_allclose(F, Fa[:, ::-1], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(J, Ja[:, ::-1, :], rtol=1e-12, atol=1e-12)
    with pytest.raises(ValueError, match="column"):
        surf4.Map.complex("v^2 - u^3 +")


@pytest.mark.parametrize("P, what", [
    (np.zeros((5, 3)), r"shape \(N, 4\)"),
    (np.zeros((5, 4, 1)), r"shape \(N, 4\)"),
    (np.zeros(5), r"shape \(N, 4\)"),
    (np.zeros((5, 4), dtype=complex), "real numbers"),
    (np.array([["a", "b", "c", "d"]]), "real numbers"),
    ([[1, 2], [3]], ""),
])
def test_eval_refuses_bad_arrays(P, what):
    with pytest.raises(ValueError, match=what):
        surf4.Map.preset("a").eval(P)


@pytest.mark.parametrize("box, what", [
    ([[0, 1]] * 3, r"shape \(4, 2\)"),
    (np.zeros((4, 3)), r"shape \(4, 2\)"),
    ([[1, 0]] * 4, "lo > hi"),
    ([[0, np.nan]] * 4, "lo > hi"),
    (np.zeros((4, 2), dtype=bool), "real numbers"),
])
def test_enclose_refuses_bad_boxes(box, what):
    with pytest.raises(ValueError, match=what):
        surf4.Map.preset("a").enclose(box)

"""The .rpl codec: encode options and targets, decode, the streaming decoder, errors."""

import numpy as np
import pytest

import ripple
from conftest import grid


def test_round_trip_and_determinism(anim):
    data = ripple.encode(anim.positions, anim.triangles, step=1e-3, frame_rate=25)
    assert isinstance(data, bytes)
    assert ripple.encode(anim.positions, anim.triangles, step=1e-3, frame_rate=25) == data
    back = ripple.decode(data)
    assert back.positions.shape == anim.positions.shape
    assert back.positions.dtype == np.float32
    np.testing.assert_array_equal(back.triangles, anim.triangles)
    assert back.frame_rate == 25
    assert back.info["frames"] == anim.nframes and back.info["levels"] >= 2
    assert back.uvs is None  # the stream format holds no texture coordinates yet
    diag = np.linalg.norm(anim.positions.reshape(-1, 3).ptp(axis=0))
    assert np.abs(back.positions - anim.positions).max() < 5e-3 * diag


def test_rate_targets(anim):
    data, st = ripple.encode_with_stats(anim.positions, anim.triangles, bpvf=4)
    rate = ripple.bpvf(len(data), anim.nverts, anim.nframes)
    assert 0.95 * 4 <= rate <= 1.05 * 4 and st["passes"] > 1
    assert st["total_bytes"] == len(data)
    data = ripple.encode(anim.positions, anim.triangles, max_error=2e-3)
    m = ripple.metrics(anim, ripple.decode(data))
    assert m["max_error"] <= 2e-3
    coarse = ripple.encode(anim.positions, anim.triangles, quality=10)
    fine = ripple.encode(anim.positions, anim.triangles, quality=90)
    assert len(coarse) < len(fine)


def test_options(anim):
    data, st = ripple.encode_with_stats(anim.positions, anim.triangles, keyframe_interval=4,
                                        metadata="source=test")
    assert st["random_access_blocks"] == 3 and st["meta_bytes"] > 0
    assert ripple.decode(data).info["keyframe_interval"] == 4
    a = grid(n=24, frames=12)
    _, st = ripple.encode_with_stats(a.positions, a.triangles, hierarchy="adaptive",
                                     block_threshold=0.001, min_block=2, adapt_first_level=0,
                                     teleport=False, long_term_lag="off", relax="isotropic")
    assert st["blocks"] >= 1
    # the look-ahead: latency 0 writes a stream without windows (coder version 3), fixed
    # windows and the window search (the default) streams with them; all decode to the
    # same shape
    a = grid(n=16, frames=20)
    plain = ripple.encode(a.positions, a.triangles, latency=0)
    windows = ripple.encode(a.positions, a.triangles, latency=8, window_search=False)
    searched = ripple.encode(a.positions, a.triangles, latency=8)
    assert searched == ripple.encode(a.positions, a.triangles, latency=8, window_search=True)
    assert plain != windows
    for d in (plain, windows, searched):
        assert ripple.decode(d).positions.shape == a.positions.shape
    with pytest.raises(ripple.InvalidArgumentError):
        ripple.encode(a.positions, a.triangles, latency=1000)
    with pytest.raises(TypeError):
        ripple.encode(anim.positions, anim.triangles, keyframe_intervall=4)
    with pytest.raises(ripple.InvalidArgumentError):
        ripple.encode(anim.positions, anim.triangles, bpvf=2, step=1e-3)
    with pytest.raises(ripple.InvalidArgumentError):
        ripple.encode(anim.positions, anim.triangles, hierarchy="wobbly")
    with pytest.raises(ripple.InvalidArgumentError) as e:  # the C library's check
        ripple.encode(anim.positions, anim.triangles, rdo_lambda=-1)
    assert e.value.code == -1
    with pytest.raises(ripple.RangeError):  # an index past the vertices
        ripple.encode(anim.positions, anim.triangles + anim.nverts)
    with pytest.raises(ripple.RangeError):  # unreachable
        ripple.encode(anim.positions, anim.triangles, bpvf=1e-4)


def test_decode_errors_name_the_byte(anim):
    data = ripple.encode(anim.positions, anim.triangles)
    with pytest.raises(ripple.TruncatedError) as e:
        ripple.decode(data[: len(data) - 40])
    assert e.value.byte is not None and e.value.byte > 0
    bad = bytearray(data)
    bad[len(bad) // 2] ^= 0x55
    with pytest.raises(ripple.FormatError) as e:
        ripple.decode(bytes(bad))
    assert e.value.byte is not None and "byte" in e.value.message
    with pytest.raises(ripple.LimitError):
        ripple.decode(data, max_vertices=10)
    with pytest.raises(ripple.Error):
        ripple.decode(b"not a stream at all")


def test_streaming_decoder(anim):
    data = ripple.encode(anim.positions, anim.triangles, keyframe_interval=3)
    whole = ripple.decode(data).positions
    dec = ripple.Decoder()
    assert dec.info is None and dec.read_frame() is None
    got = []
    rng = np.random.default_rng(1)
    pos = 0
    while pos < len(data):
        n = int(rng.integers(1, 200))
        dec.feed(data[pos:pos + n])
        pos += n
        for xyz in dec:
            assert dec.last_frame == len(got)
            got.append(xyz)
    dec.finish()
    assert dec.ended and len(got) == anim.nframes
    np.testing.assert_array_equal(np.stack(got), whole)
    assert dec.info["vertices"] == anim.nverts
    np.testing.assert_array_equal(dec.triangles, anim.triangles)
    # seek back: the decoder holds only input it has not consumed, so it asks for the
    # stream again from the block holding frame 7
    off = dec.seek(7)
    assert 0 < off < len(data) and dec.fed_until == off
    out = np.empty((anim.nverts, 3), np.float32)
    assert dec.read_frame(out=out) is None
    dec.feed(data[off:])
    normals = np.empty_like(out)
    r = dec.read_frame(out=out, normals=normals)
    assert r is out and dec.last_frame == 7
    np.testing.assert_array_equal(out, whole[7])
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1, atol=1e-5)
    with pytest.raises(ripple.RangeError):
        dec.seek(anim.nframes)
    # a new decoder seeking from the index alone, fed from the offset it names
    d2 = ripple.Decoder()
    head = 0
    while d2.info is None:  # the header, connectivity, hierarchy and index
        d2.feed(data[head:head + 64])
        head += 64
    off = d2.seek(5)
    assert d2.fed_until == max(off, head)  # where to go on feeding
    d2.feed(data[d2.fed_until:])
    np.testing.assert_array_equal(d2.read_frame(), whole[5])


def test_streaming_truncated(anim):
    data = ripple.encode(anim.positions, anim.triangles)
    dec = ripple.Decoder()
    dec.feed(data[:-30])
    frames = list(dec)
    assert len(frames) < anim.nframes + 1
    with pytest.raises(ripple.TruncatedError) as e:
        dec.finish()
    assert e.value.byte is not None


def test_prepare(anim):
    """prepare() says False until the input fed reaches the first frame and the window after
    it, True then; the frames read after it are those of a plain decode, bit for bit."""
    for latency in (0, 4):
        data = ripple.encode(anim.positions, anim.triangles, latency=latency)
        whole = ripple.decode(data).positions
        dec = ripple.Decoder()
        assert dec.prepare() is False  # nothing fed
        pos, answers = 0, []
        while pos < len(data):
            dec.feed(data[pos:pos + 97])
            pos += 97
            answers.append(dec.prepare())
            if answers[-1]:
                break
        assert answers[-1] is True and answers[:-1] == [False] * (len(answers) - 1)
        assert len(answers) > 1
        dec.feed(data[pos:])
        got = list(dec)
        dec.finish()
        assert len(got) == anim.nframes
        np.testing.assert_array_equal(np.stack(got), whole)
        assert dec.prepare() is True  # the stream read: nothing to prepare

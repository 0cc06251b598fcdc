"""The render kernel's pieces: sampling hash and strata, texture dispatch, ties, rows and threads."""

from __future__ import annotations

import numpy as np
import pytest

from fdd_engine.frame import SurfaceBlend
from fdd_engine.render import handmade as hm
from fdd_engine.render.kernel import ext
from fdd_engine.render.phong import PhongOptions, render_phong, salt
from fdd_engine.render.textures import TEXTURE_NAMES, evaluate_texture
from fdd_engine.render.threads import render_threads
from fdd_lang import ir


def _offsets(ix: int, iy: int, spp: int, seed: int) -> np.ndarray:
    """The kernel's sub-pixel offsets of one pixel's samples, as render_row computes them."""
    nx = int(np.ceil(np.sqrt(spp)))
    ny = int(np.ceil(spp / nx))
    return np.array([(((k % nx) + ext.uniform(ix, iy, k, salt(1, seed))) / nx,
                      ((k // nx) + ext.uniform(ix, iy, k, salt(2, seed))) / ny) for k in range(spp)])


def test_sampling_hash_is_uniform_deterministic_and_decorrelated() -> None:
    values = np.array([ext.uniform(ix, iy, k, salt(1, 0)) for ix in range(20) for iy in range(20)
                       for k in range(4)])
    assert np.all((values > 0.0) & (values < 1.0))
    assert abs(values.mean() - 0.5) < 0.02 and abs(values.var() - 1 / 12) < 0.01
    assert len(np.unique(values)) == values.size
    assert ext.uniform(3, 4, 2, salt(1, 5)) == ext.uniform(3, 4, 2, salt(1, 5))
    assert ext.uniform(3, 4, 2, salt(1, 5)) != ext.uniform(3, 4, 2, salt(2, 5))  # the two axes
    # any Python seed is well defined: negative and huge ones wrap modulo 2^32
    assert salt(1, -7) == salt(1, 2**32 - 7) and salt(2, 2**40 + 3) == salt(2, 3)


def test_samples_are_stratified_per_pixel() -> None:
    for spp, (nx, ny) in ((4, (2, 2)), (6, (3, 2)), (16, (4, 4))):
        off = _offsets(3, 4, spp, seed=5)
        for k, (ox, oy) in enumerate(off):
            assert (k % nx) / nx <= ox < (k % nx + 1) / nx
            assert (k // nx) / ny <= oy < (k // nx + 1) / ny
        assert not np.array_equal(off, _offsets(4, 4, spp, seed=5))  # another pixel, other jitter
        assert not np.array_equal(off, _offsets(3, 4, spp, seed=6))  # another seed, too


def test_numpy_modulo_port() -> None:
    for a in (-7.5, -6.0, -0.0, 0.0, 1e-300, 5.9, 6.0, 13.25, -1e-17):
        assert ext.pymod(a, 6.0) == np.mod(a, 6.0)
        assert np.signbit(ext.pymod(a, 6.0)) == np.signbit(np.mod(a, 6.0))


def test_texture_dispatch_gives_each_name_its_own_pattern_and_refuses_unknown_ids() -> None:
    rng = np.random.default_rng(2)
    uv, local = rng.uniform(-2.0, 3.0, (300, 2)), rng.uniform(-2.0, 2.0, (300, 3))
    patterns = {name: evaluate_texture(name, uv, local, 1.3) for name in TEXTURE_NAMES}
    for i, name in enumerate(TEXTURE_NAMES):
        one = np.array(ext.procedural(i, *uv[7], *local[7], 1.3))
        assert np.array_equal(one, patterns[name][7])
    for a in TEXTURE_NAMES:  # no two ids draw the same pattern (a default branch would)
        for b in TEXTURE_NAMES:
            assert a == b or not np.array_equal(patterns[a], patterns[b]), (a, b)
    with pytest.raises(ValueError, match="unknown procedural texture id"):
        ext.procedural(len(TEXTURE_NAMES), 0.1, 0.2, 0.0, 0.0, 0.0, 1.0)


def test_ties_go_to_the_first_primitive_in_both_variants() -> None:
    """Two coincident spheres and two coincident planes: the first of each pair is drawn."""
    def plain(rgb: tuple[float, float, float]) -> ir.SurfaceState:
        return ir.SurfaceState(0, 0, diffuse=rgb)

    red, green, blue = plain((0.9, 0.0, 0.0)), plain((0.0, 0.9, 0.0)), plain((0.0, 0.0, 0.9))
    objs = [hm.state("a", ir.Sphere(0.8), position=(0, 0.6, 0.8), surface=red),
            hm.state("b", ir.Sphere(0.8), position=(0, 0.6, 0.8), surface=blue),
            hm.state("p", ir.Plane(3, 3), surface=SurfaceBlend(green)),
            hm.state("q", ir.Plane(3, 3), surface=blue)]
    f = hm.frame(objs, hm.camera_state((-4, -1, 2), (0, 0.3, 0.3)), ambient=(1, 1, 1))
    images = {}
    for spp in (1, 5):
        images[spp] = render_phong(f, 40, 30, PhongOptions(spp=spp))
        ref = render_phong(f, 40, 30, PhongOptions(spp=spp, variant="reference"))
        assert np.array_equal(images[spp], ref)
    seen = images[1].reshape(-1, 3)
    assert np.sum(seen[:, 0] > 0.5) > 10 and np.sum(seen[:, 1] > 0.5) > 10  # sphere a, plane p
    assert np.all(seen[:, 2] == 0.0)  # sphere b and plane q never win


def _scene():
    objs = [hm.state("ball", ir.Sphere(0.8), position=(0, 0.6, 0.8),
                     surface=ir.SurfaceState(0, 0, kind="texture", texture="rubik", scale=2.0)),
            hm.state("floor", ir.Plane(4, 4), surface=ir.SurfaceState(0, 0, diffuse=(0.6, 0.6, 0.6))),
            hm.state("sun", ir.Light((1, 1, 1), 1.0), position=(-2, -3, 5))]
    return hm.frame(objs, hm.camera_state((-4, -1, 2), (0, 0.3, 0.3)), ambient=(0.1, 0.1, 0.1))


@pytest.mark.parametrize("height", [1, 2, 3, 37])
def test_every_row_is_drawn_once_whatever_the_thread_count(height: int) -> None:
    """Threads take rows one at a time from a shared counter: with more threads than rows, or one
    thread, every row comes out the same bytes (a row drawn twice or never would differ: the image
    starts uninitialised, and a row shows whether it was drawn as the only non-background one)."""
    f = _scene()
    images = []
    for n in (1, 2, 3, 8):
        with render_threads(n):
            images.append(render_phong(f, 24, height, PhongOptions(spp=4, background=(0.2, 0.3, 0.4))))
    for img in images[1:]:
        assert np.array_equal(img, images[0])
    assert np.all(np.isfinite(images[0])) and images[0].min() >= 0.0


def test_render_threads_is_per_thread_and_restored() -> None:
    from fdd_engine.render import threads as th

    before = th.threads()
    with render_threads(1):
        assert th.threads() == 1
        seen: list[int] = []
        import threading

        t = threading.Thread(target=lambda: seen.append(th.threads()))
        t.start()
        t.join()
        assert seen == [before]  # another thread keeps the process default
    assert th.threads() == before


def test_the_kernel_refuses_arrays_of_the_wrong_layout() -> None:
    """A wrong dtype or column count is a ValueError from the kernel's checks, not a crash."""
    t, k, aux = np.empty(1), np.empty(1, np.int64), np.empty(1, np.int64)
    pi, pf = np.zeros((1, 9), np.int64), np.zeros((1, 29))
    seg, chunk = np.zeros((0, 10)), np.zeros((0, 4))
    o, d = np.zeros((1, 3)), np.ones((1, 3))
    with pytest.raises(ValueError, match="prim_f"):
        ext.closest_hits(pi, pf[:, :20].copy(), seg, chunk, o, d, False, t, k, aux)
    with pytest.raises(ValueError, match="prim_i"):
        ext.closest_hits(pi.astype(np.int32), pf, seg, chunk, o, d, False, t, k, aux)
    with pytest.raises(ValueError, match="t_out"):
        ext.closest_hits(pi, pf, seg, chunk, o, d, False, t.astype(np.float32), k, aux)
    with pytest.raises(ValueError, match="C-contiguous"):
        ext.closest_hits(pi, pf, seg, chunk, np.zeros((3, 2)).T, d, False, t, k, aux)

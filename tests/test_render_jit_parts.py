"""The render kernel's pieces: sampling hash and strata, texture dispatch, ties, row order."""

from __future__ import annotations

import numpy as np
import pytest

from fdd_engine.frame import SurfaceBlend
from fdd_engine.render import handmade as hm
from fdd_engine.render import jit_kernels as kern
from fdd_engine.render import jit_textures as jt
from fdd_engine.render.phong import PhongOptions, render_phong, row_stride, salt
from fdd_engine.render.textures import TEXTURE_NAMES, evaluate_texture
from fdd_lang import ir


def _offsets(ix: int, iy: int, spp: int, seed: int) -> np.ndarray:
    """The kernel's sub-pixel offsets of one pixel's samples, as render_row computes them."""
    nx = int(np.ceil(np.sqrt(spp)))
    ny = int(np.ceil(spp / nx))
    return np.array([(((k % nx) + kern.uniform(ix, iy, k, salt(1, seed))) / nx,
                      ((k // nx) + kern.uniform(ix, iy, k, salt(2, seed))) / ny) for k in range(spp)])


def test_sampling_hash_is_uniform_deterministic_and_decorrelated() -> None:
    values = np.array([kern.uniform(ix, iy, k, salt(1, 0)) for ix in range(20) for iy in range(20)
                       for k in range(4)])
    assert np.all((values > 0.0) & (values < 1.0))
    assert abs(values.mean() - 0.5) < 0.02 and abs(values.var() - 1 / 12) < 0.01
    assert len(np.unique(values)) == values.size
    assert kern.uniform(3, 4, 2, salt(1, 5)) == kern.uniform(3, 4, 2, salt(1, 5))
    assert kern.uniform(3, 4, 2, salt(1, 5)) != kern.uniform(3, 4, 2, salt(2, 5))  # the two axes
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
        assert jt.pymod(a, 6.0) == np.mod(a, 6.0)
        assert np.signbit(jt.pymod(a, 6.0)) == np.signbit(np.mod(a, 6.0))


def test_texture_dispatch_gives_each_name_its_own_pattern_and_refuses_unknown_ids() -> None:
    rng = np.random.default_rng(2)
    uv, local = rng.uniform(-2.0, 3.0, (300, 2)), rng.uniform(-2.0, 2.0, (300, 3))
    patterns = {name: evaluate_texture(name, uv, local, 1.3) for name in TEXTURE_NAMES}
    for i, name in enumerate(TEXTURE_NAMES):
        one = np.array(jt.procedural(i, *uv[7], *local[7], 1.3))
        assert np.array_equal(one, patterns[name][7])
    for a in TEXTURE_NAMES:  # no two ids draw the same pattern (a default branch would)
        for b in TEXTURE_NAMES:
            assert a == b or not np.array_equal(patterns[a], patterns[b]), (a, b)
    with pytest.raises(ValueError, match="unknown procedural texture id"):
        jt.procedural(len(TEXTURE_NAMES), 0.1, 0.2, 0.0, 0.0, 0.0, 1.0)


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


@pytest.mark.parametrize("height", [1, 2, 3, 36, 240, 480, 1080, 2160, 997])
def test_row_stride_visits_every_row_once(height: int) -> None:
    s = row_stride(height)
    rows = sorted((i * s) % height for i in range(height))
    assert rows == list(range(height))
    if height >= 36:  # spread: the first half of the iterations covers both halves of the image
        first = [(i * s) % height for i in range(height // 2)]
        assert min(first) < height // 4 and max(first) > 3 * height // 4

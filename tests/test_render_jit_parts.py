"""The JIT engine's pieces against their numpy twins: sampling hash, textures, pictures, ties."""

from __future__ import annotations

import zlib

import numpy as np
import pytest

from fdd_engine.frame import SurfaceBlend
from fdd_engine.render import handmade as hm
from fdd_engine.render import jit_kernels as kern
from fdd_engine.render import jit_textures as jt
from fdd_engine.render.camera import _uniform, sample_offsets
from fdd_engine.render.jit import _salt
from fdd_engine.render.jit_scene import texture_ids
from fdd_engine.render.phong import PhongOptions, render_phong
from fdd_engine.render.textures import TEXTURES, sample_bilinear
from fdd_lang import ir


def test_sampling_hash_is_camera_uniform_bit_for_bit() -> None:
    rng = np.random.default_rng(11)
    ix = rng.integers(0, 5000, 300)
    iy = rng.integers(0, 5000, 300)
    k = rng.integers(0, 256, 300)
    for seed in (0, 1, 12345, -7, 2**40 + 3):
        for salt in (1, 2):
            ref = _uniform(ix, iy, k, salt, seed)
            got = np.array([kern.uniform(int(a), int(b), int(c), _salt(salt, seed))
                            for a, b, c in zip(ix, iy, k, strict=True)])
            assert np.array_equal(got, ref)
    # and the stratification around it: offsets of pixel (3, 4) at spp 6 (a 3 x 2 grid)
    ox, oy = sample_offsets(np.array([3]), np.array([4]), 6, seed=5)
    got = [((s % 3) + kern.uniform(3, 4, s, _salt(1, 5))) / 3 for s in range(6)]
    assert np.array_equal(np.array(got), ox[0])
    assert not np.array_equal(np.array(got), oy[0])


def test_numpy_modulo_port() -> None:
    for a in (-7.5, -6.0, -0.0, 0.0, 1e-300, 5.9, 6.0, 13.25, -1e-17):
        assert jt.pymod(a, 6.0) == np.mod(a, 6.0)
        assert np.signbit(jt.pymod(a, 6.0)) == np.signbit(np.mod(a, 6.0))


@pytest.mark.parametrize("name", sorted(TEXTURES))
@pytest.mark.slow
def test_each_texture_kernel_matches_its_numpy_twin(name: str) -> None:
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    n = 2000
    uv = rng.uniform(-2.0, 3.0, (n, 2))
    local = rng.uniform(-2.0, 2.0, (n, 3))
    tid = texture_ids()[name]
    for scale in (1.0, 2.5):
        ref = TEXTURES[name].fn(uv if TEXTURES[name].dims == 2 else local, scale)
        got = np.array([jt.procedural(tid, u, v, x, y, z, scale)
                        for (u, v), (x, y, z) in zip(uv, local, strict=True)])
        assert got.shape == ref.shape
        # a fused multiply-add may move a point across a cell edge, or change the escape step of a
        # mandelbrot point on the set's chaotic boundary: a few points in a thousand may differ
        off = np.abs(got - ref).max(axis=1) > 1e-12
        assert off.mean() <= 0.003, f"{off.sum()} of {n} points differ"
        assert np.ptp(ref) > 0.1  # the sample points see the pattern, not one flat colour


@pytest.mark.slow
def test_picture_kernel_matches_sample_bilinear() -> None:
    rng = np.random.default_rng(5)
    img = rng.random((5, 7, 3))
    uv = rng.uniform(-1.5, 2.5, (300, 2))
    meta = np.array([[4, 5, 7]], dtype=np.int64)  # offset 4: the picture follows four other texels
    pixels = np.concatenate([np.zeros((4, 3)), img.reshape(-1, 3)])
    for scale in (1.0, 3.0):
        ref = sample_bilinear(img, uv, scale)
        got = np.array([jt.picture(pixels, meta, 0, u, v, scale) for u, v in uv])
        assert np.abs(got - ref).max() <= 1e-12


def test_ties_go_to_the_first_primitive_in_both_engines() -> None:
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
        images[spp] = render_phong(f, 40, 30, PhongOptions(spp=spp, engine="jit"))
        assert np.array_equal(images[spp], render_phong(f, 40, 30, PhongOptions(spp=spp, engine="numpy")))
    seen = images[1].reshape(-1, 3)
    assert np.sum(seen[:, 0] > 0.5) > 10 and np.sum(seen[:, 1] > 0.5) > 10  # sphere a, plane p
    assert np.all(seen[:, 2] == 0.0)  # sphere b and plane q never win


@pytest.mark.parametrize("height", [1, 2, 3, 36, 240, 480, 1080, 2160, 997])
def test_row_stride_visits_every_row_once(height: int) -> None:
    from fdd_engine.render.jit import row_stride

    s = row_stride(height)
    rows = sorted((i * s) % height for i in range(height))
    assert rows == list(range(height))
    if height >= 36:  # spread: the first half of the iterations covers both halves of the image
        first = [(i * s) % height for i in range(height // 2)]
        assert min(first) < height // 4 and max(first) > 3 * height // 4

"""Renderers: evaluated frames (fdd_engine.frame) in, linear RGB float32 images (H, W, 3) out.

One module per concept (docs/render.md): camera, clip, raster, shapes, lights, textures, materials,
phong, wireframe, image; handmade builds frames without a scene file (tests, benchmarks).
"""

from fdd_engine.render.camera import View
from fdd_engine.render.image import ImageError, read_image, write_image
from fdd_engine.render.materials import RenderError
from fdd_engine.render.phong import PhongOptions, render_phong
from fdd_engine.render.wireframe import WireframeOptions, render_wireframe

__all__ = ["ImageError", "PhongOptions", "RenderError", "View", "WireframeOptions", "read_image",
           "render_phong", "render_wireframe", "write_image"]

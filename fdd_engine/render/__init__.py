"""Renderers: evaluated frames (fdd_engine.frame) in, linear RGB float32 images (H, W, 3) out.

One module per concept (docs/render.md): camera, clip, raster, shapes, lights, textures, errors,
phong (the ray tracer's front; its compiled C kernel in kernel.c, packed.py, bvh.py), wireframe,
image; handmade builds frames without a scene file (tests, benchmarks). What each kind of object
is (its ray test, outline, export) lives in fdd_engine.shapes. Nothing is imported here, so that a
command pays only for the modules it uses.
"""

"""Exporters of evaluated frames to other renderers.

mitsuba.py is the public entry (frame_to_dict, write_xml, choose_variant, render_dict); the parts:
mitsuba_nodes (neutral scene tree, XML and load_dict writers), mitsuba_sensor (camera, film),
mitsuba_shapes (primitives), mitsuba_surface (BSDFs, baked textures, emission), mitsuba_resources
(files beside the scene), mitsuba_runtime (lazy import, variant choice, rendering, log capture),
mitsuba_film (one XML per frame with shared resources); crosscheck (matched render vs Mitsuba).
Nothing here imports Mitsuba at import time. docs/mitsuba.md has the mapping.
"""

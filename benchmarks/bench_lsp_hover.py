"""Hover with pictures and fdd/frames through the real `fdd-lsp` over stdio (issue 11 targets:
hover with images ≤ 100 ms p95 warm and ≤ 300 ms cold; fdd/frames for 100 frames ≤ 100 ms).

Run: .venv/bin/python -m benchmarks.bench_lsp_hover
A pygls client starts `fdd-lsp`, opens the examples and a generated scene, and hovers every object:
the first hover of an object is cold (its pictures are rendered while the request waits, up to the
server's budget), the following ones are warm (cached); after an edit the pre-warmed pictures of
the new version are measured too. The anchor, measured in the same run and interleaved, is the
engine's own wireframe render of one 320 x 200 frame of the same scene (`render_wireframe`):
figures are given as latencies and as multiples of that anchor.
"""

from __future__ import annotations

import asyncio
import os
import re
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from fdd_lsp import model
from lsprotocol import types
from pygls.lsp.client import BaseLanguageClient
from pygls.protocol import JsonRPCResponseMessage, _result_field_structure_hook

from fdd_engine.render.wireframe import render_wireframe
from fdd_engine.time import evaluate_frame
from fdd_lang.compiler import compile_text

ROOT = Path(__file__).resolve().parent.parent
SERVER = os.path.join(os.path.dirname(sys.executable), "fdd-lsp")
_IMG = re.compile(r"data:image/png;base64,")


def generated(n: int = 40) -> str:
    """n spheres on keys, each with three states with displacements, a camera and cuts."""
    out = ["scene { duration 12 fps 25 }", "light sun at (0, 0, 10)"]
    for i in range(n):
        out.append(f"key k{i} at ({i % 8}, {i // 8}, 0)")
        out.append(f"sphere s{i} radius 0.3 in k{i} {{")
        out.append("  track {")
        out.append(f"    at 0: p (0, 0, {0.5 + (i % 3) * 0.2})")
        out.append("    at 3 .. 5: p (0, 0, 2) d wheel((0, 0, 1), 0.5) d translation((1, 0, 0))")
        out.append("    at 8: p (0.5, 0.5, 1) C0")
        out.append("  }")
        out.append("}")
    out += ["camera cam at (3.5, -12, 6) {", "  track {", "    at 0 .. 12: l k20 target", "  }", "}",
            "camera top at (3.5, 2, 20)", "cut 0 cam", "cut 6 top"]
    return "\n".join(out) + "\n"


_ANCHOR_SCENE = compile_text((ROOT / "examples/thesis_demo.fdd").read_text(), "<bench>").scene


def anchor() -> float:
    """The engine's wireframe of one 320 x 200 frame of the thesis demo (evaluation included)."""
    t0 = time.perf_counter()
    render_wireframe(evaluate_frame(_ANCHOR_SCENE, 1.0), 320, 200)
    return time.perf_counter() - t0


def p95(xs: list[float]) -> float:
    return float(np.percentile(xs, 95)) if xs else float("nan")


async def hover(client: BaseLanguageClient, uri: str, line: int, ch: int) -> tuple[float, int]:
    t0 = time.perf_counter()
    h = await client.text_document_hover_async(types.HoverParams(types.TextDocumentIdentifier(uri),
                                                                 types.Position(line, ch)))
    dt = time.perf_counter() - t0
    return dt, (len(_IMG.findall(h.contents.value)) if h is not None else -1)


def object_positions(text: str) -> list[tuple[int, int]]:
    scene = compile_text(text, "<bench>").scene
    return [(o.name_span.start.line, o.name_span.start.character + 1) for o in scene.objects]


async def run() -> int:
    client = BaseLanguageClient("bench-lsp-hover", "1")
    await client.start_io(SERVER)
    await client.initialize_async(types.InitializeParams(capabilities=types.ClientCapabilities()))
    client.initialized(types.InitializedParams())
    docs = [("thesis_demo", (ROOT / "examples/thesis_demo.fdd").read_text()),
            ("ballet", (ROOT / "examples/ballet.fdd").read_text()),
            ("generated-40", generated())]
    cold: list[float] = []
    cold_imgs: list[int] = []
    warm: list[float] = []
    warm_after_edit: list[float] = []
    anchors: list[float] = []
    for name, text in docs:
        uri = f"file:///bench/{name}.fdd"
        item = types.TextDocumentItem(uri, "fdd", 1, text)
        client.text_document_did_open(types.DidOpenTextDocumentParams(item))
        positions = object_positions(text)
        for line, ch in positions:
            anchors.append(anchor())
            dt, n = await hover(client, uri, line, ch)
            cold.append(dt)
            cold_imgs.append(n)
        await asyncio.sleep(1.0)  # let renders that missed the budget land in the cache
        for _ in range(3):
            for line, ch in positions:
                dt, n = await hover(client, uri, line, ch)
                if n >= 2:
                    warm.append(dt)
        # an edit: the hovered objects' pictures are pre-warmed for the new version
        edited = text + "\n# edited\n"
        whole = types.TextDocumentContentChangeWholeDocument(edited)
        client.text_document_did_change(types.DidChangeTextDocumentParams(
            types.VersionedTextDocumentIdentifier(2, uri), [whole]))
        await asyncio.sleep(1.5)
        for line, ch in positions[-3:]:
            dt, n = await hover(client, uri, line, ch)
            warm_after_edit.append(dt)
    # fdd/frames: 100 frames of an example, both encodings. pygls's client turns every JSON object of
    # a custom result into a namedtuple of a new class (~0.1 s for these results); VS Code's client
    # only parses the JSON, so the "raw" runs keep the result as parsed JSON.
    uri = "file:///bench/thesis_demo.fdd"
    frames: dict[tuple[str, str], list[float]] = {}
    conv = client.protocol._converter
    for _ in range(5):
        for client_kind in ("pygls", "raw"):
            if client_kind == "raw":
                conv.register_structure_hook(JsonRPCResponseMessage, lambda obj, cls: cls(**obj))
            else:
                conv.register_structure_hook(JsonRPCResponseMessage, _result_field_structure_hook)
            for enc in ("json", "f32"):
                t0 = time.perf_counter()
                await client.protocol.send_request_async("fdd/frames", {
                    "textDocument": {"uri": uri}, "start": 0.0, "end": 10.0, "count": 100, "width": 640,
                    "height": 480, "camera": {"kind": "active"}, "encoding": enc})
                frames.setdefault((client_kind, enc), []).append(time.perf_counter() - t0)
    inproc: dict[str, list[float]] = {"json": [], "f32": []}
    for _ in range(5):
        for enc in inproc:
            t0 = time.perf_counter()
            model.frames(_ANCHOR_SCENE, 1, 0.0, 10.0, 100, 640, 480, {"kind": "active"}, encoding=enc)
            inproc[enc].append(time.perf_counter() - t0)
    await client.shutdown_async(None)
    client.exit(None)
    await client.stop()
    a = statistics.median(anchors)
    ms = 1000.0
    load = os.getloadavg()
    print(f"machine: {os.cpu_count()} cores, load average {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f}")
    print(f"anchor (engine wireframe, one 320x200 frame): median {a * ms:.1f} ms")
    full = sum(n >= 2 for n in cold_imgs)
    for label, xs in (("cold", cold), ("warm", warm)):
        print(f"hover {label}: n={len(xs)}  median {statistics.median(xs) * ms:.1f} ms  "
              f"p95 {p95(xs) * ms:.1f} ms  ({p95(xs) / a:.2f}x anchor)")
    print(f"  cold hovers answered with both pictures: {full}/{len(cold)}")
    print(f"hover after an edit (pre-warmed): n={len(warm_after_edit)}  median "
          f"{statistics.median(warm_after_edit) * ms:.1f} ms  p95 {p95(warm_after_edit) * ms:.1f} ms")
    for enc, xs in inproc.items():
        f = statistics.median(xs)
        print(f"fdd/frames, thesis demo, 100 frames 640x480, {enc}: the plain function {f * ms:.1f} ms "
              f"({f / a:.2f}x anchor)")
    for (kind, enc), xs in frames.items():
        m = statistics.median(xs)
        print(f"  round trip, {kind} client, {enc}: median {m * ms:.1f} ms ({m / a:.2f}x anchor)")
    return 0


def main() -> int:
    return asyncio.run(run())


if __name__ == "__main__":
    sys.exit(main())

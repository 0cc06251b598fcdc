"""Keystroke latency of the language server, measured the way an editor sees it.

A real LSP client (pygls) starts `fdd-lsp` over stdio, opens generated 2,000- and 10,000-line
scenes (classic and extended, ~45 tokens a line, states with displacements) and times, from the
`didChange` it sends to the `publishDiagnostics` of that version:
  changed   one number of a line in the middle changed
  inserted  one new line inserted in the middle
  deleted   that line deleted again
  pasted    a 200-line block of new lines (other ones each round: nothing of it is in a cache)
            inserted in the middle (and deleted again, not timed)
and a cold open (a fresh document: `didOpen` -> diagnostics), interleaved with the edits; the
edit/cold-open ratio is the machine-independent form of the target. Also: completion latency,
the server's own parser time for the same edits (in this process: what the server adds), and
the server's memory after 10,000 edits of a 10,000-line document (RSS, /proc).

Targets (issue 11): median <= 30 ms, p95 <= 50 ms at 2,000 lines; <= 60 / 100 ms at 10,000;
edit <= 5 % of a cold open; completion <= 30 ms; memory after 10,000 edits <= 2x after the first.
Prints what it measured; exits 0.

    .venv/bin/python -m benchmarks.bench_lsp [--quick] [--sizes 2000,10000] [--no-memory | --memory-only]
"""

from __future__ import annotations

import argparse
import asyncio
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

from lsprotocol import types
from pygls.lsp.client import BaseLanguageClient

from fdd_lang.compiler import IncrementalParser

SERVER = [str(Path(sys.executable).with_name("fdd-lsp"))]
PASTE = 200


def classic_line(i: int) -> str:
    """46 tokens: a classic sphere with four states, two of them with displacements."""
    return (
        f'NEW "FDDObj.ReadSphere" 0.{i % 9 + 1} t( 0 1 C1 p {i % 50} {i % 7} 1 ) '
        f'( 2 3 C1 d "FDDDis.NewWheel" 0 0 1 {i % 3 + 1} va 1 ) ( 4 5 C0 p 1 {i % 97} 2 ) '
        f'( 6 7 C1 d "FDDDis.NewSalto" 1 0 0 {i % 2 + 1} )'
    )


def extended_line(i: int) -> str:
    """50 tokens: a named sphere with two states on one line."""
    return (
        f"sphere s{i} radius 0.5 {{ track {{ at 0 .. 1: p ({i % 50}, {i % 7}, 1) "
        f"d wheel((0, 0, 1), {i % 3 + 1}) at 2 .. 3: p (1, {i % 97}, 2) va 1 }} }}"
    )


def scene(kind: str, n: int) -> list[str]:
    make = classic_line if kind == "classic" else extended_line
    lines = ["light lamp at (0, -5, 6)"] + [make(i) for i in range(n - 1)]
    return lines + [""]


class Client(BaseLanguageClient):
    def __init__(self) -> None:
        super().__init__("bench-lsp", "1")
        self.got: dict[tuple[str, int | None], tuple[float, int]] = {}
        self.event = asyncio.Event()

        @self.feature(types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
        def publish(ls: Client, params: types.PublishDiagnosticsParams) -> None:
            ls.got[params.uri, params.version] = (time.perf_counter(), len(params.diagnostics))
            ls.event.set()

        @self.feature(types.WINDOW_LOG_MESSAGE)
        def log(ls: Client, params: types.LogMessageParams) -> None:
            print("server:", params.message[:300], file=sys.stderr)

    async def wait(self, uri: str, version: int, timeout: float = 300.0) -> tuple[float, int]:
        async def go() -> tuple[float, int]:
            while (uri, version) not in self.got:
                self.event.clear()
                await self.event.wait()
            return self.got[uri, version]

        return await asyncio.wait_for(go(), timeout)


class Doc:
    def __init__(self, client: Client, uri: str, lines: list[str]) -> None:
        self.c, self.uri, self.lines, self.version = client, uri, list(lines), 1

    async def open(self) -> float:
        t = time.perf_counter()
        self.c.text_document_did_open(
            types.DidOpenTextDocumentParams(types.TextDocumentItem(self.uri, "fdd", 1, "\n".join(self.lines)))
        )
        done, n = await self.c.wait(self.uri, 1)
        assert n == 0, f"the generated scene has {n} diagnostics"
        return done - t

    def send(self, l0: int, c0: int, l1: int, c1: int, text: str) -> tuple[int, float]:
        self.version += 1
        rng = types.Range(types.Position(l0, c0), types.Position(l1, c1))
        t = time.perf_counter()
        self.c.text_document_did_change(
            types.DidChangeTextDocumentParams(
                types.VersionedTextDocumentIdentifier(version=self.version, uri=self.uri),
                [types.TextDocumentContentChangePartial(range=rng, text=text)],
            )
        )
        return self.version, t

    async def timed(self, l0: int, c0: int, l1: int, c1: int, text: str) -> float:
        v, t = self.send(l0, c0, l1, c1, text)
        done, _ = await self.c.wait(self.uri, v)
        return done - t

    # the edits, each keeping self.lines in step with the server's text
    async def change(self, i: int, k: int) -> float:
        line = self.lines[i]
        col = line.index(" t( 0 1") - 1 if line.startswith("NEW") else line.index("radius 0.") + 9
        new = str((k % 8) + 1)
        self.lines[i] = line[:col] + new + line[col + 1 :]
        return await self.timed(i, col, i, col + 1, new)

    async def insert(self, i: int, text: str) -> float:
        self.lines.insert(i, text)
        return await self.timed(i, 0, i, 0, text + "\n")

    async def delete(self, i: int, count: int = 1) -> float:
        del self.lines[i : i + count]
        return await self.timed(i, 0, i + count, 0, "")

    async def paste(self, i: int, block: list[str]) -> float:
        self.lines[i:i] = block
        return await self.timed(i, 0, i, 0, "\n".join(block) + "\n")


def _stats(xs: list[float]) -> str:
    xs = sorted(xs)
    p95 = xs[min(len(xs) - 1, round(0.95 * (len(xs) - 1)))]
    return f"median {statistics.median(xs) * 1000:6.1f} ms  p95 {p95 * 1000:6.1f} ms  (n={len(xs)})"


def _rss(pid: int) -> int:
    with open(f"/proc/{pid}/status", encoding="ascii") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
    raise RuntimeError("no VmRSS")


async def latency(client: Client, tmp: Path, kind: str, n: int, rounds: int) -> None:
    lines = scene(kind, n)
    make = classic_line if kind == "classic" else extended_line
    doc = Doc(client, (tmp / f"{kind}{n}.fdd").as_uri(), lines)
    first_cold = await doc.open()
    times: dict[str, list[float]] = {"changed": [], "inserted": [], "deleted": [], "pasted": [], "cold": []}
    mid = n // 2
    for r in range(rounds):
        cold = Doc(client, (tmp / f"{kind}{n}-cold{r}.fdd").as_uri(), lines)
        times["cold"].append(await cold.open())
        client.text_document_did_close(types.DidCloseTextDocumentParams(types.TextDocumentIdentifier(cold.uri)))
        for k in range(3):
            times["changed"].append(await doc.change(mid + 3 * k + r, r * 3 + k))
            times["inserted"].append(await doc.insert(mid + k, make(n + 10 * r + k)))
            times["deleted"].append(await doc.delete(mid + k))
        block = [make(n + 1000 + PASTE * r + j) for j in range(PASTE)]
        times["pasted"].append(await doc.paste(mid, block))
        await doc.delete(mid, PASTE)
    print(f"-- {kind}, {n} lines ({len(lines[1])} characters a line): first open {first_cold * 1000:.0f} ms")
    cold_med = statistics.median(times["cold"])
    for what in ("changed", "inserted", "deleted", "pasted", "cold"):
        share = statistics.median(times[what]) / cold_med * 100
        ratio = "" if what == "cold" else f"  = {share:5.1f} % of a cold open"
        print(f"  {what:8s} {_stats(times[what])}{ratio}")
    # completion at the start of a new line in the middle and after `p ` in a state
    comp: list[float] = []
    for k in range(15):
        pos = types.Position(mid + k, 0)
        t = time.perf_counter()
        await client.text_document_completion_async(
            types.CompletionParams(types.TextDocumentIdentifier(doc.uri), pos)
        )
        comp.append(time.perf_counter() - t)
    print(f"  completion {_stats(comp)}")
    # the parser alone (this process), for the same kinds of edit
    ip = IncrementalParser(str(tmp / "alone.fdd"))
    text = "\n".join(lines)
    ip.update(text)
    alone: dict[str, list[float]] = {"changed": [], "inserted": []}
    for k in range(rounds * 3):
        ed = list(lines)
        old, new = ("0.", "1.") if kind == "classic" else ("0.5", "0.7")
        ed[mid + k] = ed[mid + k].replace(old, new, 1)
        t = time.perf_counter()
        ip.update("\n".join(ed))
        alone["changed"].append(time.perf_counter() - t)
        ip.update(text)
        ins = lines[:mid] + [make(n + 77 + k)] + lines[mid:]
        t = time.perf_counter()
        ip.update("\n".join(ins))
        alone["inserted"].append(time.perf_counter() - t)
        ip.update(text)
    for what, xs in alone.items():
        print(f"  parser alone, {what:8s} {_stats(xs)}")
    client.text_document_did_close(types.DidCloseTextDocumentParams(types.TextDocumentIdentifier(doc.uri)))


async def memory(client: Client, tmp: Path, pid: int, n: int, edits: int) -> None:
    lines = scene("classic", n)
    doc = Doc(client, (tmp / "memory.fdd").as_uri(), lines)
    await doc.open()
    await doc.change(n // 2, 0)
    after_first = _rss(pid)
    t = time.perf_counter()
    for k in range(1, edits + 1):
        i = (k * 7919) % (n - 2) + 1
        line = doc.lines[i]
        col = line.index(" t( 0 1") - 1
        new = str((k % 8) + 1)
        doc.lines[i] = line[:col] + new + line[col + 1 :]
        v, _ = doc.send(i, col, i, col + 1, new)
        if k % 100 == 0:  # an editor's burst: the server coalesces what it has not started yet
            await client.wait(doc.uri, v)
    end = _rss(pid)
    print(
        f"-- memory, {n}-line classic document, {edits} edits in {time.perf_counter() - t:.0f} s: server RSS "
        f"{after_first / 2**20:.0f} MiB after the first edit, {end / 2**20:.0f} MiB after the last "
        f"({end / after_first:.2f}x)"
    )


async def run(args: argparse.Namespace) -> None:
    client = Client()
    await client.start_io(*SERVER)
    pid = client._server.pid  # type: ignore[attr-defined]
    await client.initialize_async(types.InitializeParams(capabilities=types.ClientCapabilities()))
    client.initialized(types.InitializedParams())
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        sizes = () if args.memory_only else args.sizes or ((2000,) if args.quick else (2000, 10000))
        for n in sizes:
            for kind in ("classic", "extended"):
                await latency(client, tmp, kind, n, rounds=3 if args.quick or n > 2000 else 6)
        if not args.no_memory:
            await memory(client, tmp, pid, 10000, 1000 if args.quick else 10000)
    await client.shutdown_async(None)
    client.exit(None)
    await client.stop()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="2,000 lines only, fewer rounds, 1,000 edits")
    ap.add_argument("--no-memory", action="store_true", help="skip the 10,000-edit memory run")
    ap.add_argument("--memory-only", action="store_true", help="only the memory run (on a fresh server)")
    ap.add_argument("--sizes", type=lambda s: tuple(int(x) for x in s.split(",")), default=None,
                    help="scene sizes in lines, comma-separated (default 2000,10000; --quick: 2000)")
    args = ap.parse_args(argv if argv is not None else [])
    print(f"machine: {os.cpu_count()} CPUs, load {os.getloadavg()[0]:.1f}; server: {' '.join(SERVER)}")
    asyncio.run(run(args))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

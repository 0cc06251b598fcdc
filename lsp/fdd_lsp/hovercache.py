"""Hover pictures rendered off the request path and cached by (document, version, picture).

A hover asks for its pictures and waits for them only up to a budget; what is not ready by then
is left out of that answer (the text comes first) and lands in the cache for the next hover.
Jobs of a version that is no longer the document's latest are dropped before they start, so a
hover never waits behind a render of another version. After a change the pictures the user
hovered last are rendered again for the new version once the edits pause (pre-warming).
"""

from __future__ import annotations

import logging
import threading
from collections import OrderedDict
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor

from fdd_lsp.hovertext import Picture
from fdd_lsp.png import data_uri, encode_png, to_rgb8

log = logging.getLogger(__name__)

Key = tuple


class Stale(Exception):
    """The picture's document version has been superseded before its render started."""


class ImageCache:
    def __init__(self, workers: int = 2, capacity: int = 256) -> None:
        self._pool = ThreadPoolExecutor(workers, thread_name_prefix="fdd-hover")
        self._lock = threading.Lock()
        self._done: OrderedDict[Key, str] = OrderedDict()
        self._running: dict[Key, Future[str]] = {}
        self._latest: dict[str, int | None] = {}
        self.capacity = capacity
        self.rendered = 0  # pictures rendered so far (for tests and benchmarks)

    def note_version(self, uri: str, version: int | None) -> None:
        with self._lock:
            self._latest[uri] = version

    def forget(self, uri: str) -> None:
        with self._lock:
            self._latest.pop(uri, None)
            for k in [k for k in self._done if k[0] == uri]:
                del self._done[k]

    def get(self, uri: str, version: int | None, pic: Picture) -> str | None:
        key = (uri, version, *pic.key)
        with self._lock:
            uri_ = self._done.get(key)
            if uri_ is not None:
                self._done.move_to_end(key)
            return uri_

    def request(self, uri: str, version: int | None, pic: Picture) -> Future[str]:
        """A future of the picture's `data:` URI (already done when cached; shared while running)."""
        key = (uri, version, *pic.key)
        with self._lock:
            hit = self._done.get(key)
            if hit is not None:
                f: Future[str] = Future()
                f.set_result(hit)
                return f
            running = self._running.get(key)
            if running is not None:
                return running
            fut = self._pool.submit(self._render, key, uri, version, pic.render)
            self._running[key] = fut
            return fut

    def _render(self, key: Key, uri: str, version: int | None, render: Callable) -> str:
        try:
            with self._lock:
                if uri in self._latest and self._latest[uri] != version:
                    raise Stale(f"{uri} version {version} superseded")
            out = data_uri(encode_png(to_rgb8(render())))
            with self._lock:
                self._done[key] = out
                self.rendered += 1
                while len(self._done) > self.capacity:
                    self._done.popitem(last=False)
            return out
        finally:
            with self._lock:
                self._running.pop(key, None)

    def shutdown(self) -> None:
        self._pool.shutdown(wait=False, cancel_futures=True)


class Prewarmer:
    """Re-renders, for each new version of a document, the pictures its last hovers showed, once
    the document has been quiet for `delay` seconds (a burst of keystrokes renders once)."""

    def __init__(self, cache: ImageCache, delay: float = 0.2, remember: int = 3) -> None:
        self.cache = cache
        self.delay = delay
        self.remember = remember
        self._recent: dict[str, list[Callable]] = {}
        self._timers: dict[str, threading.Timer] = {}
        self._lock = threading.Lock()

    def remember_hover(self, uri: str, pictures_for: Callable) -> None:
        """`pictures_for(analysis)` gives the pictures of the same hover in another version (or ())."""
        with self._lock:
            lst = self._recent.setdefault(uri, [])
            lst.insert(0, pictures_for)
            del lst[self.remember:]

    def changed(self, uri: str, version: int | None, analysis: object) -> None:
        self.cache.note_version(uri, version)
        with self._lock:
            old = self._timers.pop(uri, None)
            if old is not None:
                old.cancel()
            if not self._recent.get(uri):
                return
            timer = threading.Timer(self.delay, self._warm, (uri, version, analysis))
            timer.daemon = True
            self._timers[uri] = timer
            timer.start()

    def _warm(self, uri: str, version: int | None, analysis: object) -> None:
        with self._lock:
            recipes = list(self._recent.get(uri, ()))
        for pictures_for in recipes:
            try:
                pics = pictures_for(analysis)
            except Exception:  # noqa: BLE001 - a hover target that no longer exists has nothing to warm
                log.debug("nothing to pre-warm for %s", uri, exc_info=True)
                continue
            for pic in pics:
                self.cache.request(uri, version, pic)

    def forget(self, uri: str) -> None:
        with self._lock:
            self._recent.pop(uri, None)
            t = self._timers.pop(uri, None)
            if t is not None:
                t.cancel()

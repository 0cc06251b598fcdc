"""Text to checked IR: the document parser with its statement cache, and the compile entry points.

`DocumentParser` is the incremental core the language server keeps per open document: lines are
tokenized once per distinct text, statements parsed once per distinct text (a statement that
only moved is reused, its spans shifted by lowering), and `stats` says how much was redone.
"""

from __future__ import annotations

import os
from bisect import bisect_left
from collections.abc import Callable, Hashable
from dataclasses import dataclass
from typing import NamedTuple

from fdd_lang import ir
from fdd_lang.checks import CheckCache, check_scene
from fdd_lang.diagnostics import Diagnostic, Severity
from fdd_lang.keywords import statement_list
from fdd_lang.lexer import BAD, COMMENT, LineCache, LineScan, normalize
from fdd_lang.lower import Lowering, SourceFile, Splice, Trace, Unit, overgrown
from fdd_lang.parser import ParsedStatement, gc_paused, parse_statement_at
from fdd_lang.sources import Project, read_source
from fdd_lang.span import Anchor, Pos, Span, shifted
from fdd_lang.statements import Stmt, open_comment_of, statement_text, walk


@dataclass(frozen=True)
class CompileResult:
    scene: ir.Scene | None  # None only when nothing could be lowered; otherwise a best-effort scene
    diagnostics: tuple[Diagnostic, ...]

    @property
    def ok(self) -> bool:
        return not any(d.severity is Severity.ERROR for d in self.diagnostics)


@dataclass
class ParseStats:
    statements: int = 0  # statements in the last update
    reparsed: int = 0  # statements parsed (cache misses) in the last update
    total_reparsed: int = 0
    lines_scanned: int = 0  # lines tokenized in the last update
    lowered: int = 0  # object statements lowered (not reused) in the last update
    walked: int = 0  # lines the last update's split walked (the edited region when it was spliced)
    kept: int = 0  # main-file statements whose lowering the last update took over (Lowering.spliced)
    checked: int = 0  # objects whose object checks ran (not reused) in the last update




class _Rec(NamedTuple):
    """One statement of a parsed version and what came of it: its unit (None for junk) and its
    syntax diagnostics, kept so that the next version can take it over unchanged (DocumentParser).
    `stmt` and `diags` hold the lines of the version that made the record; `at` (its unit's too)
    holds where the statement is now: a splice moves it instead of copying the record."""

    stmt: Stmt
    unit: Unit | None
    diags: tuple[Diagnostic, ...]
    at: Anchor


def _placed(rec: _Rec) -> Stmt:
    """The record's statement at its current lines."""
    st = rec.stmt
    d = rec.at.line - st.line
    return st if d == 0 else Stmt(st.line + d, st.index, st.end_line + d, st.end_index, st.junk, st.fast)


def _diags_now(rec: _Rec) -> tuple[Diagnostic, ...]:
    """The record's syntax diagnostics at its current lines."""
    d = rec.at.line - rec.stmt.line
    return rec.diags if d == 0 or not rec.diags else tuple(shifted(x, d) for x in rec.diags)


# scans, records, `~`, statements parsed, and the `(*` still open at the end (line, columns) or None
_Parsed = tuple[list[LineScan], list["_Rec"], tuple[int, int] | None, int, tuple[int, int, int] | None]
_Kept = tuple[int, int, int]  # a splice's kept records: the first k, the last t (old index j0 on)


class _Version(NamedTuple):
    lines: list[str]
    scans: list[LineScan]
    recs: list[_Rec]
    tilde: tuple[int, int] | None
    units: list[Unit]  # the SourceFile's, which a next version's Splice refers to
    nounit: list[int]  # indexes of the records without a unit (junk), ascending


def _begins_line(st: Stmt, scans: list[LineScan]) -> bool:
    """Whether a statement starts at its line's first significant token (nothing before it on the
    line but comments): the split from that line on depends on nothing above it."""
    if st.fast:
        return True
    if st.junk:
        return False
    for i, tok in enumerate(scans[st.line].tokens):
        if tok.kind is not COMMENT:
            return i == st.index
    return False


class DocumentParser:
    """Parses successive versions of one file, reusing every unchanged line and statement.

    A version that differs from the last in one region (an edit) is spliced: the statements before
    the region and after it are taken over from the last version (those after it moved by the
    lines the edit added or removed), and only the region is scanned, split and parsed
    (docs/frontend.md, "Incremental updates"). Anything else is parsed whole, from the caches.
    """

    def __init__(self, file: str = "<text>", *, fast: bool = True, one_shot: bool = False) -> None:
        self.file = file
        self.fast = fast
        self.one_shot = one_shot
        self.lines = LineCache(fast)
        self.cache: dict[tuple[int, str], ParsedStatement] = {}
        self.stats = ParseStats()
        self._last: _Version | None = None

    def parse(self, text: str, base_dir: str) -> SourceFile:
        text = normalize(text)
        lines = text.split("\n")
        before = self.lines.scanned
        last = self._last
        kept: _Kept | None = None
        with gc_paused():
            done = self._splice(lines) if last is not None else None
            if done is None:
                done = self._whole(lines)
            else:
                done, kept = done
            scans, recs, tilde, reparsed, open_comment = done
        splice = None
        if kept is not None and last is not None:
            # the kept records' units are the last version's: sliced, not collected again
            k, t, j0 = kept
            old = last.nounit
            a, b = bisect_left(old, k), bisect_left(old, j0)
            head, tail = k - a, t - (len(old) - b)
            units = last.units[:head]
            units.extend([r.unit for r in recs[k : len(recs) - t] if r.unit is not None])
            if tail:
                units.extend(last.units[len(last.units) - tail :])
            nounit = old[:a] + [i for i in range(k, len(recs) - t) if recs[i].unit is None]
            nounit.extend([x - j0 + len(recs) - t for x in old[b:]])
            splice = Splice(last.units, head, tail, len(lines) - len(last.lines))
        else:
            units = [r.unit for r in recs if r.unit is not None]
            nounit = [i for i, r in enumerate(recs) if r.unit is None]
        self._last = None if self.one_shot else _Version(lines, scans, recs, tilde, units, nounit)
        diags = [d for r in recs if r.diags for d in _diags_now(r)]
        if open_comment is not None:
            li, c0, c1 = open_comment
            diags.append(
                Diagnostic(
                    Severity.ERROR,
                    "E104",
                    "unterminated comment: '(*' is never closed by '*)'",
                    Span(self.file, Pos(li, c0), Pos(li, c1)),
                )
            )
        self.stats.statements = len(recs)
        self.stats.reparsed = reparsed
        self.stats.total_reparsed += reparsed
        self.stats.lines_scanned = self.lines.scanned - before
        return SourceFile(self.file, base_dir, units, diags, splice)

    def _whole(self, lines: list[str]) -> _Parsed:
        """Every line through the caches: scan, split and the statements' parses.

        One-shot, a line's scan is let go as soon as the statements on it are parsed (the caches
        keep none: there is no next version): the tokens of a file take as much memory as its
        syntax trees, which then reuse it instead of faulting in fresh pages. The scans returned
        are then None; the open comment at the end is found before they go."""
        scans = self.lines.scan(lines)
        if self.fast:
            self.lines.unfast(lines, scans)
        stmts, tilde, _ = walk(scans, 0)
        self.stats.walked = len(scans)
        reparsed = self.lines.fresh_fast
        old, new = self.cache, {}
        recs: list[_Rec] = []
        open_comment = open_comment_of(scans, tilde)
        streamed = self.one_shot
        if streamed:
            self.lines.release()
        done = 0  # scans[:done] are let go
        n = len(stmts)
        for k, st in enumerate(stmts):
            rec, parsed = self._statement(k, st, stmts, scans, lines, tilde, new, old)
            recs.append(rec)
            reparsed += parsed
            if streamed:  # up to the next statement's first line, which its end error may read
                stop = stmts[k + 1].line if k + 1 < n else len(scans)
                while done < stop:
                    scans[done] = None  # type: ignore[call-overload]
                    done += 1
        self.cache = new
        return scans, recs, tilde, reparsed, open_comment

    def _splice(self, lines: list[str]) -> tuple[_Parsed, _Kept] | None:
        """The new version from the last one and the region between their common first and last
        lines; None where that does not apply (the last version ended at `~`, the caches are
        `overgrown`, the comment state after the region changed)."""
        last = self._last
        assert last is not None
        old_lines, old_scans, old_recs = last.lines, last.scans, last.recs
        n_old, n_new = len(old_lines), len(lines)
        if last.tilde is not None:
            return None
        if overgrown(len(self.lines), n_new) or overgrown(len(self.cache), len(old_recs)):
            return None  # the whole parse prunes them to this version's lines and statements
        m = min(n_old, n_new)
        p = 0
        while p < m and lines[p] == old_lines[p]:
            p += 1
        if p == n_old == n_new:
            self.stats.walked = 0
            same = (old_scans, old_recs, None, 0, open_comment_of(old_scans, None))
            return same, (len(old_recs), 0, len(old_recs))
        s = 0
        while s < m - p and lines[n_new - 1 - s] == old_lines[n_old - 1 - s]:
            s += 1
        delta = n_new - n_old
        # restart at the last statement before line p that begins its line (or at the top)
        k0 = bisect_left(old_recs, p, key=lambda r: r.at.line) - 1
        while k0 >= 0 and not _begins_line(_placed(old_recs[k0]), old_scans):
            k0 -= 1
        if k0 < 0:
            k0, start = 0, 0
        else:
            start = old_recs[k0].at.line
        in_comment = old_scans[start - 1].in_comment_after if start > 0 else False
        stop = n_new - s  # the first line of the unchanged tail
        mid = self.lines.scan_range(lines, start, stop, in_comment)
        after = mid[-1].in_comment_after if mid else in_comment
        if after != (old_scans[n_old - s - 1].in_comment_after if n_old - s > 0 else False):
            return None  # the tail is read in another comment state now
        scans = old_scans[:start] + mid + old_scans[n_old - s :]
        if self.fast:
            self.lines.unfast(lines, scans, start, stop)
        walked, tilde, synced = walk(scans, start, sync_from=stop)
        self.stats.walked = (synced if synced is not None else len(scans)) - start
        tail: list[_Rec] = []
        j0 = len(old_recs)
        if synced is not None:
            j0 = bisect_left(old_recs, synced - delta, key=lambda r: r.at.line)
            if j0 >= len(old_recs) or old_recs[j0].at.line != synced - delta:
                return None  # cannot happen (the tail's split is the last one's); parse it whole
            tail = old_recs[j0:]
            if delta:  # moved, not copied: the last version is superseded
                for r in tail:
                    r.at.line += delta
        reparsed = self.lines.fresh_fast
        stmts = walked + [_placed(tail[0])] if tail else walked  # the next statement, for end errors
        recs = old_recs[:k0]
        cache = self.cache
        head = k0  # records from the top that are the last version's own
        for k, st in enumerate(walked):
            rec, parsed = self._statement(k, st, stmts, scans, lines, tilde, cache, cache)
            if head == k0 + k < j0:  # walked again only to find where the edit begins?
                was = old_recs[head]
                if (_placed(was) == st and _diags_now(was) == rec.diags
                        and (was.unit is None) == (rec.unit is None)
                        and (rec.unit is None or was.unit.key == rec.unit.key)):
                    rec = was
                    head += 1
            recs.append(rec)
            reparsed += parsed
        recs.extend(tail)
        return (scans, recs, tilde, reparsed, open_comment_of(scans, tilde)), (head, len(tail), j0)

    def _statement(
        self,
        k: int,
        st: Stmt,
        stmts: list[Stmt],
        scans: list[LineScan],
        lines: list[str],
        tilde: tuple[int, int] | None,
        new: dict[tuple[int, str], ParsedStatement],
        old: dict[tuple[int, str], ParsedStatement],
    ) -> tuple[_Rec, int]:
        """One statement's unit and diagnostics, its parse from the caches when it was seen before;
        and 1 when it was parsed now."""
        file = self.file
        if st.fast:
            fl = scans[st.line].fast
            at = Anchor(st.line)
            return _Rec(st, Unit(fl, at, None, (fl.span[1], lines[st.line])), (), at), 0
        if st.junk:
            tok = scans[st.line].tokens[st.index]
            where = Span(file, Pos(st.line, tok.col), Pos(st.line, tok.end))
            if tok.kind is BAD:
                d = Diagnostic(Severity.ERROR, "E102", f"unexpected character {tok.text!r}", where)
            else:
                d = Diagnostic(
                    Severity.ERROR, "E101", f"unexpected '{tok.text}': expected {statement_list()}", where
                )
            return _Rec(st, None, (d,), Anchor(st.line)), 0
        key = statement_text(lines, scans, st)
        ps = new.get(key) or old.get(key)
        parsed = 0
        if ps is None:
            ps = parse_statement_at(scans, st, fast=self.fast)
            parsed = 1
        new[key] = ps
        base = st.line
        diags = [
            Diagnostic(Severity.ERROR, code, msg, Span(file, Pos(r[0] + base, r[1]), Pos(r[2] + base, r[3])))
            for code, msg, r in ps.diags
        ]
        if ps.end_error is not None:
            diags.append(self._end_error(ps.end_error, k, stmts, scans, tilde, lines))
        at = Anchor(base)
        return _Rec(st, Unit(ps.node, at, ps.damage, key), tuple(diags), at), parsed

    def forget(self) -> None:
        """Drop the line and statement caches (a one-shot compile has no next version to reuse them)."""
        self.lines = LineCache(self.fast)
        self.cache = {}
        self._last = None

    def _end_error(
        self, message: str, k: int, stmts: list, scans: list, tilde: tuple[int, int] | None, lines: list[str]
    ) -> Diagnostic:
        """A statement ended early: blame the token that ended it (next statement, `~`) or the file's end."""
        expected = message
        file = self.file
        if k + 1 < len(stmts):
            nxt = stmts[k + 1]
            if nxt.fast:  # a classic line kept without tokens: it starts with NEW
                col = scans[nxt.line].fast.span[1]
                text, c0, c1 = "NEW", col, col + 3
            else:
                tok = scans[nxt.line].tokens[nxt.index]
                text, c0, c1 = tok.text, tok.col, tok.end
            return Diagnostic(
                Severity.ERROR,
                "E101",
                f"expected {expected} before '{text}'",
                Span(file, Pos(nxt.line, c0), Pos(nxt.line, c1)),
            )
        if tilde is not None:
            li, col = tilde
            return Diagnostic(
                Severity.ERROR,
                "E101",
                f"expected {expected} before '~'",
                Span(file, Pos(li, col), Pos(li, col + 1)),
            )
        end_line = len(lines) - 1
        end = Pos(end_line, len(lines[end_line]))
        return Diagnostic(
            Severity.ERROR, "E103", f"unexpected end of file: expected {expected}", Span(file, end, end)
        )


def _sorted(diags: list[Diagnostic]) -> tuple[Diagnostic, ...]:
    seen: set[tuple] = set()
    out: list[Diagnostic] = []
    for d in sorted(diags, key=lambda d: (d.span.file, d.span.start, d.span.end, d.code, d.message)):
        k = (d.span.file, d.span.start, d.span.end, d.code, d.message)
        if k not in seen:
            seen.add(k)
            out.append(d)
    return tuple(out)


class IncrementalParser:
    """Compiles successive versions of one document; only changed statements are parsed again.

    `update(text)` gives the same CompileResult as `compile_text(text, file, base_dir=...)`.
    Included files are re-read when their modification time or size changes. `reader(path)`, when
    given, may supply an included file's text instead of the disk, as (stamp, text) (a language
    server passes the unsaved text of an open editor); None means: read the disk.
    """

    def __init__(
        self,
        file: str = "<text>",
        base_dir: str | None = None,
        *,
        fast: bool = True,
        allow_roots: tuple[str, ...] = (),
        reader: Callable[[str], tuple[Hashable, str] | None] | None = None,
        one_shot: bool = False,
    ) -> None:
        self.file = file
        self.base_dir = (
            base_dir
            if base_dir is not None
            else (os.path.dirname(os.path.abspath(file)) if not file.startswith("<") else os.getcwd())
        )
        self.doc = DocumentParser(file, fast=fast, one_shot=one_shot)
        self.fast = fast
        # includes and pictures must stay in base_dir's tree or an allowed root (fdd_lang/sources.py)
        self.project = Project.around(self.base_dir, allow_roots)
        self.reader = reader
        self._includes: dict[str, tuple[Hashable, DocumentParser, SourceFile]] = {}
        self.one_shot = one_shot  # compile_text: keep no caches for a next version (less peak memory)
        self._lowered: dict = {}
        self._trace: Trace | None = None  # the main file's lowering, for splicing the next one
        self._checked = CheckCache()  # per-object check results, for the next version
        #: the parsed main file of the last update, and the included files it read (by path)
        self.source: SourceFile | None = None
        self.included: dict[str, SourceFile] = {}

    @property
    def stats(self) -> ParseStats:
        return self.doc.stats

    def _load(self, path: str) -> SourceFile:
        self.project.contain(path, "include")
        given = self.reader(path) if self.reader is not None else None
        if given is None:
            st = os.stat(path)
            stamp: Hashable = (st.st_mtime_ns, st.st_size)
        else:
            stamp = given[0]
        hit = self._includes.get(path)
        if hit is not None and hit[0] == stamp:
            self.included[path] = hit[2]
            return hit[2]
        text = read_source(path) if given is None else given[1]
        dp = hit[1] if hit is not None else DocumentParser(path, fast=self.fast)
        src = dp.parse(text, os.path.dirname(path))
        self._includes[path] = (stamp, dp, src)
        self.included[path] = src
        return src

    def update(self, text: str) -> CompileResult:
        main = os.path.normpath(os.path.abspath(self.file)) if not self.file.startswith("<") else None
        with gc_paused():  # everything here is acyclic: the collector would only rescan it, often
            src = self.doc.parse(text, self.base_dir)
            self.source = src
            self.included = {}
            if self.one_shot:  # the tokens of every line go before lowering and checks add the IR
                self.doc.forget()
            low = Lowering(self._load, self._lowered, picture=self.project.picture, trace=self._trace,
                           tracing=not self.one_shot)
            low.lower_file(src, main)
            scene = low.scene(self.file)
            self.doc.stats.lowered = low.lowered
            self.doc.stats.kept = low.kept
            if self.one_shot:
                checked = CheckCache()
            else:
                self._lowered = low.new_cache
                self._trace = low.trace
                checked = self._checked
                checked.moved = low.moved
            diags = list(low.diags)
            diags.extend(check_scene(scene, checked))
            self.doc.stats.checked = checked.checked
            return CompileResult(scene, _sorted(diags))


def compile_text(text: str, file: str = "<text>", *, base_dir: str | None = None,
                 allow_roots: tuple[str, ...] = ()) -> CompileResult:
    """Parse, lower and check a scene text. Never raises for any input text. Includes and pictures
    must lie in base_dir's tree or in one of `allow_roots` (fdd_lang/sources.py)."""
    try:
        return IncrementalParser(file, base_dir, allow_roots=tuple(allow_roots), one_shot=True).update(text)
    except RecursionError:
        span = Span(file, Pos(0, 0), Pos(0, 0))
        return CompileResult(None, (Diagnostic(Severity.ERROR, "E101", "input nested too deeply", span),))


def compile_file(path: str | os.PathLike[str], *, allow_roots: tuple[str, ...] = ()) -> CompileResult:
    """Compile a file; I/O problems (missing, not a regular file, too large, not UTF-8) raise
    sources.SourceError, an OSError (the CLI turns it into exit status 2)."""
    path = os.fspath(path)
    text = read_source(path)
    return compile_text(text, path, base_dir=os.path.dirname(os.path.abspath(path)), allow_roots=allow_roots)


__all__ = [
    "CompileResult",
    "DocumentParser",
    "IncrementalParser",
    "ParseStats",
    "compile_file",
    "compile_text",
]

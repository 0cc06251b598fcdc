"""`fddc` start-up: a subcommand imports only its own modules (what a process loads, not a timer).

The speed target itself (`fddc check` of a one-line file and `fddc --help` within 0.25 s) lives in
benchmarks/bench_frontend.py; here is what makes it possible and must not regress.
"""

from __future__ import annotations

import json
import subprocess
import sys

from fdd_engine.cli import _COMMANDS, build_parser

HEAVY = ("mitsuba", "dask", "OpenImageIO")
#: The compiled render kernel and the module that checks its build: only renders load them.
KERNEL = ("fdd_engine.render._kernel", "fdd_engine.render.kernel")

_PROBE = """
import json, sys
from fdd_engine.cli import main
try:
    rc = main(sys.argv[1:])
except SystemExit as exc:
    rc = exc.code
print(json.dumps({"rc": rc, "modules": sorted(sys.modules)}))
"""


def _modules(*args: str, full: bool = False) -> tuple[int, set[str]]:
    """Run `fddc ARGS` in a fresh interpreter; its exit status and the top-level modules it imported
    (full: every module's full name)."""
    p = subprocess.run([sys.executable, "-c", _PROBE, *args], capture_output=True, text=True, timeout=120)
    last = p.stdout.strip().splitlines()[-1]
    data = json.loads(last)
    return data["rc"], set(data["modules"]) if full else {m.split(".")[0] for m in data["modules"]}


def test_check_of_a_one_line_file_imports_no_engine_heavyweights(tmp_path):
    f = tmp_path / "one.fdd"
    f.write_text("sphere s radius 1\n")
    rc, mods = _modules("check", str(f))
    assert rc == 0
    assert "fdd_lang" in mods  # the probe really ran the check
    assert not mods & set(HEAVY), mods & set(HEAVY)
    assert not _modules("check", str(f), full=True)[1] & set(KERNEL), "fddc check loaded the render kernel"


def test_help_imports_neither_the_language_nor_the_engine():
    rc, mods = _modules("--help")
    assert rc == 0
    assert not mods & {"lark", "fdd_lang", "numpy", *HEAVY}


def test_lazy_help_is_the_full_help():
    """The one-line stand-ins print exactly what the modules would register."""
    assert build_parser(["--help"]).format_help() == build_parser(full=True).format_help()


def test_command_table_matches_what_the_modules_register():
    full = build_parser(full=True)
    sub = next(a for a in full._actions if a.dest == "command")
    registered = {a.dest: a.help for a in sub._choices_actions}
    assert registered == {name: help_line for name, (_, help_line) in _COMMANDS.items()}
    for name, (module, _) in _COMMANDS.items():  # each name is registered by the module the table says
        only = build_parser([name])
        parsers = next(a for a in only._actions if a.dest == "command").choices
        real = parsers[name]
        assert "rest" not in {a.dest for a in real._actions}, name  # not the stand-in
        funcs = [real.get_default("func")] + [
            p.get_default("func")
            for a in real._actions
            if a.dest == "film_command"
            for p in a.choices.values()
        ]
        assert {f.__module__ for f in funcs if f is not None} == {f"fdd_engine.cli.{module}"}, name


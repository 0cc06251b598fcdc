from fdd_engine.cli import run

run()

"""The FDD language server (pygls 2.x): `fdd-lsp` or `python -m fdd_lsp`, over stdio.

One LSP feature per module in `features/`; handlers are thin and call plain functions that the
tests exercise without a server. Nothing in the product imports this package.
"""

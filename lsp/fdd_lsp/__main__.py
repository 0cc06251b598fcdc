"""`python -m fdd_lsp`: the language server over stdio."""

from fdd_lsp.server import main

raise SystemExit(main())

"""The server's features, one module each; `server.build_server` registers every name listed here.

Each module defines `register(server: FddServer) -> None`, which attaches its handlers with
`@server.feature(...)`. The logic lives in plain functions in the same module (or in a module they
import), tested without a server.
"""

FEATURES: tuple[str, ...] = ("sync", "hover", "model")

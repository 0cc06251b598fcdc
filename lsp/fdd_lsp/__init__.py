"""The FDD language server (pygls 2.x)."""

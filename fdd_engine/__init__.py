"""The FDD engine: space (coordinate systems), time (tracks, positioning), rendering, export."""

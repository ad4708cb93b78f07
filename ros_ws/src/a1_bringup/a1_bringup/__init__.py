"""Launch and parameter files of the A1 stack (no Python API)."""

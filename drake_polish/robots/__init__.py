"""Adapters from the bridge to real robots (optional extras; see docs/bridge.md)."""

"""Shipped SITL scenarios (TOML); see bridge.faults for the format."""

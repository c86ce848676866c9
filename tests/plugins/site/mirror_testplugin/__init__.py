"""Test-only third-party mirror plugins."""

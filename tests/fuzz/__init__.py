"""Fuzz targets for every text format mirror reads (atheris and hypothesis), and their runner.

``python -m tests.fuzz.run --seconds N [--target NAME]`` runs the coverage-guided campaign;
``tests/fuzz/test_smoke.py`` runs a short seeded smoke version in CI.
"""

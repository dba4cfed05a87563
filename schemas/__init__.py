"""Pydantic v2 models of the public API (requests, results, errors). No numpy inside."""

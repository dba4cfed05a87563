"""Shared settings of the end-to-end tests."""

from __future__ import annotations

A = {"X-API-Key": "e2e-a"}
B = {"X-API-Key": "e2e-b"}
KEYS = "e2e-a:alice,e2e-b:bob"

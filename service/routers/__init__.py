"""Thin HTTP routers: parse, call a domain service, shape the response."""

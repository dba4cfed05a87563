"""``caging serve``: run the HTTP service with uvicorn; ``caging hash-key``: make an API key entry.

The service itself (uvicorn, FastAPI) loads only when a subcommand runs, so
``caging --help`` stays light.
"""

from __future__ import annotations

import argparse
import sys

__all__ = ["register", "serve", "hash_key"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``serve`` subcommand."""
    p = subparsers.add_parser("serve", help="run the HTTP service (settings from CAGING_* environment variables)")
    p.add_argument("--host", default=None, help="bind address (default CAGING_HOST or 127.0.0.1)")
    p.add_argument("--port", type=int, default=None, help="port (default CAGING_PORT or 8000)")
    p.add_argument("--log-level", default=None, help="log level (default CAGING_LOG_LEVEL or INFO)")
    p.set_defaults(handler=serve)
    h = subparsers.add_parser(
        "hash-key",
        help="make a new API key and print it with its CAGING_API_KEYS entry (sha256:<hex>:tenant)",
        description="Prints a new random key (give it to the client) and the entry to configure (only its hash). "
        "With --stdin, hashes the key read from standard input instead of making one.",
    )
    h.add_argument("tenant", help="the tenant the key acts as")
    h.add_argument("--stdin", action="store_true", help="hash the key read from standard input (one line)")
    h.set_defaults(handler=hash_key)


def serve(args: argparse.Namespace) -> int:
    """Start uvicorn on the app built from the environment (plus the flags)."""
    import uvicorn

    from service.app import create_app
    from service.auth import check_bind
    from service.settings import Settings

    overrides = {
        k: v for k, v in (("host", args.host), ("port", args.port), ("log_level", args.log_level)) if v is not None
    }
    settings = Settings(**overrides)
    check_bind(settings)
    app = create_app(settings)
    uvicorn.run(
        app,
        host=settings.host,
        port=settings.port,
        log_level=settings.log_level.lower(),
        access_log=False,
        timeout_graceful_shutdown=10,
    )
    return 0


def hash_key(args: argparse.Namespace) -> int:
    """Print ``key=<new key>`` and ``entry=sha256:<hex>:<tenant>`` (only the entry with ``--stdin``)."""
    from service import keys

    tenant = args.tenant.strip()
    if not tenant or "," in tenant:
        print("caging hash-key: error: the tenant must be non-empty and contain no comma", file=sys.stderr)
        return 2
    if args.stdin:
        key = sys.stdin.readline().rstrip("\r\n")
        if not key:
            print("caging hash-key: error: no key on standard input", file=sys.stderr)
            return 2
    else:
        key = keys.new_key()
        print(f"key={key}")
    print(f"entry={keys.hash_key(key)}:{tenant}")
    return 0

"""``caging serve``: run the HTTP service with uvicorn.

Registered from :mod:`solver.cli`, which imports this module only when the
subcommand runs, so the solver never imports the service at module level.
"""

from __future__ import annotations

import argparse

__all__ = ["register", "serve"]


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``serve`` subcommand."""
    p = subparsers.add_parser("serve", help="run the HTTP service (settings from CAGING_* environment variables)")
    p.add_argument("--host", default=None, help="bind address (default CAGING_HOST or 127.0.0.1)")
    p.add_argument("--port", type=int, default=None, help="port (default CAGING_PORT or 8000)")
    p.add_argument("--log-level", default=None, help="log level (default CAGING_LOG_LEVEL or INFO)")
    p.set_defaults(handler=serve)


def serve(args: argparse.Namespace) -> int:
    """Start uvicorn on the app built from the environment (plus the flags)."""
    import uvicorn

    from .app import create_app
    from .auth import check_bind
    from .settings import Settings

    overrides = {k: v for k, v in (("host", args.host), ("port", args.port), ("log_level", args.log_level)) if v is not None}
    settings = Settings(**overrides)
    check_bind(settings)
    app = create_app(settings)
    uvicorn.run(app, host=settings.host, port=settings.port, log_level=settings.log_level.lower(), access_log=False,
                timeout_graceful_shutdown=10)
    return 0

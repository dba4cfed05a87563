"""Service settings, read from ``CAGING_*`` environment variables (pydantic-settings).

Every field is documented on docs/settings.md; the env var is
``CAGING_`` plus the field name in capitals (``CAGING_DATABASE_URL``).
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict

__all__ = ["Settings", "get_settings"]

_DEFAULT_HOME = Path.home() / ".caging"


class Settings(BaseSettings):
    """Everything the service can be configured with."""

    model_config = SettingsConfigDict(env_prefix="CAGING_", extra="ignore")

    host: str = Field(default="127.0.0.1", description="Bind address of `caging serve`.")
    port: int = Field(default=8000, description="Port of `caging serve`.")
    database_url: str = Field(
        default=f"sqlite:///{_DEFAULT_HOME / 'jobs.sqlite'}",
        description="Job store: SQLite file by default, postgresql+psycopg://... when shared.",
    )
    cache_url: str = Field(
        default=str(_DEFAULT_HOME / "cache"), description="Cache: a directory, or redis://host:port/db."
    )
    scheduler_address: str | None = Field(
        default=None, description="Dask scheduler (tcp://host:8786). Unset: start an embedded LocalCluster."
    )
    workers: int = Field(default=2, ge=1, description="Embedded LocalCluster worker processes.")
    api_workers: int = Field(
        default=1,
        ge=1,
        description="API processes `caging serve` runs behind its one port (uvicorn workers); the embedded "
        "LocalCluster is started once and shared by all of them.",
    )
    worker_memory_limit: str = Field(
        default="2GiB", description="Embedded worker memory limit (Dask restarts a worker above it)."
    )
    api_keys: str = Field(
        default="",
        description=(
            "Comma-separated sha256:<hex>:tenant entries (key:tenant accepted for development, with a warning). "
            "Empty (and no key file): anonymous access, served only on a loopback bind to loopback clients."
        ),
    )
    api_key_file: str | None = Field(
        default=None, description="A file of API key entries, one per line (same forms as CAGING_API_KEYS, # comments)."
    )
    anonymous_tenant: str = Field(default="public", description="Tenant of unauthenticated requests.")
    max_body_bytes: int = Field(default=8 * 1024 * 1024, description="Largest request body (413 above).")
    max_vertices: int = Field(default=5000, ge=3, description="Largest polygon vertex count (422 above).")
    max_faces: int = Field(default=50000, ge=4, description="Largest mesh face count (422 above).")
    max_mesh_vertices: int = Field(
        default=30000,
        ge=4,
        description="Largest mesh vertex count, distinct vertices (422 above); a closed mesh of F faces has about "
        "F / 2 vertices, so the default admits every mesh within max_faces.",
    )
    rate_limit_per_s: float = Field(default=200.0, description="Sustained requests per second per tenant (429 above).")
    rate_burst: int = Field(default=400, description="Burst size of the per-tenant token bucket.")
    job_timeout_s: float = Field(default=120.0, description="Wall-clock limit of one job attempt.")
    job_memory_mb: int = Field(default=1536, description="Address-space limit of one job attempt (MiB).")
    job_overdue_grace_s: float = Field(
        default=30.0,
        description="A running attempt this long past its wall-clock limit is failed by the API (hung worker).",
    )
    job_max_attempts: int = Field(default=3, ge=1, description="Attempts before a job whose worker dies fails.")
    sync_budget_s: float = Field(default=2.0, description="POST /v1/cage2d answers 202 when the job takes longer.")
    max_wait_s: float = Field(default=30.0, description="Largest ?wait= of a job long poll.")
    cors_origins: str = Field(default="", description="Comma-separated allowed CORS origins; empty: CORS off.")
    tree_memory_items: int = Field(default=64, description="Merge trees kept in the API process (LRU).")
    log_level: str = Field(default="INFO")
    quota_objects: int = Field(
        default=10000, ge=0, description="Objects one tenant may store (429 quota_objects above; 0: no quota)."
    )
    quota_bytes: int = Field(
        default=1 << 30,
        ge=0,
        description="Bytes of stored geometry one tenant may hold (413 quota_bytes above; 0: no quota).",
    )
    quota_active_jobs: int = Field(
        default=100,
        ge=0,
        description="Jobs one tenant may have queued or running at once (429 quota_active_jobs; 0: no quota).",
    )
    retention_s: float = Field(
        default=0.0, ge=0, description="Finished jobs and cache entries unused this long are removed (0: keep them)."
    )
    retention_interval_s: float = Field(default=300.0, gt=0, description="How often the retention sweep runs.")

    def cors_list(self) -> list[str]:
        return [o.strip() for o in self.cors_origins.split(",") if o.strip()]


@lru_cache
def get_settings() -> Settings:
    """Settings from the environment, read once."""
    return Settings()

"""Job status: one StrEnum, its groups, and the field type that publishes it."""

from __future__ import annotations

from typing import get_args

from schemas.jobs import JobStatus, JobStatusField


def test_the_groups_split_the_statuses() -> None:
    finished, unfinished = set(JobStatus.finished()), set(JobStatus.unfinished())
    assert finished | unfinished == set(JobStatus) and not finished & unfinished
    assert [s.is_finished for s in JobStatus] == [s in finished for s in JobStatus]
    assert unfinished == {"queued", "running"}


def test_the_field_type_lists_every_member() -> None:
    assert list(get_args(JobStatusField)) == list(JobStatus)


def test_members_are_the_strings_stored_and_sent() -> None:
    row = {"status": "cancelled"}
    assert row["status"] == JobStatus.CANCELLED and row["status"] in JobStatus.finished()
    assert str(JobStatus.RUNNING) == "running"

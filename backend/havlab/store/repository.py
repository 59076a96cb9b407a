"""Small query helpers shared by the services: fetch by id, sorted and paginated lists."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, TypeVar

from sqlalchemy import Select, func, select
from sqlalchemy.orm import Session

T = TypeVar("T")


class SortError(ValueError):
    """`sort` names a field that is not sortable; `allowed` lists the ones that are."""

    def __init__(self, sort: str, allowed: Sequence[str]) -> None:
        self.allowed = list(allowed)
        super().__init__(f"cannot sort by {sort!r}; sortable fields are {sorted(allowed)} (prefix '-' for descending)")


def get(session: Session, model: type[T], id_: int) -> T | None:
    """The row of `model` with primary key `id_`, or None."""
    return session.get(model, id_)


def page(
    session: Session,
    stmt: Select[Any],
    *,
    sortable: Mapping[str, Any],
    sort: str,
    limit: int,
    offset: int,
    tiebreak: Any,
) -> tuple[list[Any], int]:
    """Rows of `stmt` sorted by `sort` ("field" or "-field", a key of `sortable`), then `tiebreak`; and the total."""
    desc = sort.startswith("-")
    key = sort[1:] if desc else sort
    if key not in sortable:
        raise SortError(sort, list(sortable))
    column = sortable[key]
    total = session.scalar(select(func.count()).select_from(stmt.order_by(None).subquery())) or 0
    ordered = stmt.order_by(column.desc() if desc else column.asc(), tiebreak.desc() if desc else tiebreak.asc())
    rows = list(session.scalars(ordered.limit(limit).offset(offset)).unique())
    return rows, int(total)

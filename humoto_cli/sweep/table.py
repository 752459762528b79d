"""The results table of a sweep (Parquet, pyarrow): one row per run, one column per
parameter or sampled key (named by its key as written in the spec), then ``outcome``, the
metrics, ``message``, ``seed`` and ``wall_s``.  The plan's description (parameters,
sampled keys, metrics, scenario) is the file's ``hmt.sweep`` metadata.  Written to a
temporary name and renamed: a reader never sees half a table."""

from __future__ import annotations

import json
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from ..outputs import atomic_output
from .plan import Plan
from .run import INTEGER_METRICS

META = b"hmt.sweep"


class SweepError(Exception):
    """A sweep that cannot run or be read (exit code 1): its message says why."""


class TableError(SweepError):
    """A file that is not a sweep's table, or the table of another sweep."""


def _type(values: list) -> pa.DataType:
    if all(isinstance(v, bool) for v in values):
        return pa.bool_()
    if all(isinstance(v, int) and not isinstance(v, bool) for v in values):
        return pa.int64()
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        return pa.float64()
    return pa.string()


def schema(plan: Plan) -> pa.Schema:
    """The table's columns and the plan's description as metadata."""
    keys = plan.parameters + plan.sampled
    fields = [pa.field(k, _type([r.values[k] for r in plan.runs])) for k in keys]
    fields.append(pa.field("outcome", pa.string()))
    fields += [pa.field(m, pa.int64() if m in INTEGER_METRICS else pa.float64()) for m in plan.metrics]
    fields += [pa.field("message", pa.string()), pa.field("seed", pa.int64()), pa.field("wall_s", pa.float64())]
    meta = {"name": plan.name, "scenario": plan.source, "set": list(plan.fixed), "parameters": list(plan.parameters), "sampled": list(plan.sampled),
            "metrics": list(plan.metrics)}
    return pa.schema(fields, metadata={META: json.dumps(meta).encode()})


def write(path: Path, rows: list[dict], table_schema: pa.Schema) -> Path:
    """Write ``rows`` atomically (a temporary file in the same folder, then a rename)."""
    table = pa.Table.from_pylist(rows, schema=table_schema)
    try:
        with atomic_output(path) as tmp:
            pq.write_table(table, tmp)
    except OSError as exc:
        raise SweepError(f"cannot write {path}: {exc.strerror or exc}") from None
    return path


def description(table: pa.Table, path: Path) -> dict:
    """The ``hmt.sweep`` metadata of a table read from ``path``."""
    meta = (table.schema.metadata or {}).get(META)
    if meta is None:
        raise TableError(f"{path}: not the results table of `hmt sweep` (no hmt.sweep metadata)")
    return json.loads(meta)


def read(path: Path) -> tuple[pa.Table, dict]:
    """The table at ``path`` and its description (raises :class:`TableError`)."""
    try:
        table = pq.read_table(path)
    except (OSError, pa.ArrowInvalid) as exc:
        raise TableError(f"{path}: cannot read the table: {exc}") from None
    return table, description(table, path)


def finished_rows(path: Path, table_schema: pa.Schema) -> list[dict]:
    """The rows of an earlier run of the same sweep at ``path`` (``--resume``), cast to this
    sweep's columns; raises :class:`TableError` when its columns differ."""
    table, _ = read(path)
    if table.schema.names != table_schema.names:
        raise TableError(f"{path}: the table has other columns than this sweep ({', '.join(table.schema.names)}): "
                         "write to another file or run without --resume")
    try:
        return table.cast(table_schema).to_pylist()
    except (pa.ArrowInvalid, pa.ArrowNotImplementedError) as exc:
        raise TableError(f"{path}: the table's values do not fit this sweep's columns: {exc}") from None

"""Parquet traces as data tools read them: polars reads `trace.parquet` to
the very values and types `trace.csv` holds (floats bit for bit, blanks as
nulls, counts as integers).
"""

import os

import pytest

from conftest import BINARY, ROOT, run_safecell

try:
    import polars
except ImportError:
    polars = None


@pytest.fixture(autouse=True)
def need_polars():
    if polars is None:
        message = "polars is not installed: pip install -r tests/python/requirements.txt"
        if os.environ.get("SAFECELL_PYTHON_REQUIRED") == "1":
            pytest.fail(message)
        pytest.skip(message)


def traces(tmp_path, scenario):
    if not BINARY.exists():
        pytest.fail(f"{BINARY} does not exist: build it with `cargo build --release`")
    out = {}
    for fmt in ["csv", "parquet"]:
        folder = tmp_path / fmt
        done = run_safecell(
            "run", str(ROOT / "scenarios" / scenario), "--no-render", "--no-plots", "--out", str(folder),
            "--set", "sim.duration=3", "--set", f"output.trace_format={fmt}",
        )
        assert done.returncode == 0, done.stderr
        out[fmt] = folder / f"trace.{fmt}"
    return out


@pytest.mark.parametrize("scenario", ["test3_sensed.toml", "cobot_bench.toml"])
def test_polars_reads_the_parquet_trace_as_the_csv_one(tmp_path, scenario):
    files = traces(tmp_path, scenario)
    parquet = polars.read_parquet(files["parquet"])
    # The CSV read with the Parquet file's types, so that a column the run
    # left blank throughout (no object yet) is not taken for text.
    csv = polars.read_csv(files["csv"], schema=parquet.schema)
    assert parquet.columns == csv.columns
    assert parquet.height == csv.height == 3000  # 3 s at 1 ms
    for name in parquet.columns:
        a, b = parquet[name], csv[name]
        assert a.dtype == b.dtype, name
        assert a.null_count() == b.null_count(), name
        if a.dtype == polars.Float64:
            # Bit for bit: the CSV holds each float's shortest exact form.
            bits = lambda s: s.fill_null(0.0).to_numpy().view("u8").tolist()
            assert bits(a) == bits(b), name
        else:
            assert a.equals(b), name
    # Counts are integers, text is text.
    assert parquet["cycles"].dtype == polars.Int64
    assert parquet["state"].dtype == polars.String
    assert parquet["d_min"].min() > 0.0


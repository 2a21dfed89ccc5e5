"""Results stores (issue 16.4): every line is checked when read; a resumed sweep over a damaged store
says which lines it skipped (one warning line naming --store and the line numbers) and recomputes
their points; a file that is mostly damage is refused; nothing crashes."""
import json
import re

import pytest

from analysis.sweep.store import JsonlStore, check_record

SWEEP = ["sweep", "frequency-map", "--speeds", "12,15,18", "--k-betas", "4500", "--source", "eigen",
         "--workers", "1", "--no-progress", "--json"]
WARNING = re.compile(r"^shimmy sweep frequency-map: warning: --store: (\S+): skipped (\d+) damaged lines?: (.+); "
                     r"their points are recomputed$")


@pytest.fixture(scope="module")
def store_lines(tmp_path_factory):
    """The three lines of a finished 3-point sweep."""
    from analysis.cli import main

    path = tmp_path_factory.mktemp("store") / "map.jsonl"
    assert main([*SWEEP, "--store", str(path)]) == 0
    lines = path.read_bytes().splitlines(keepends=True)
    assert len(lines) == 3
    return lines


def _edit(record: bytes, how: str) -> bytes:
    rec = json.loads(record)
    if how == "no status":
        rec.pop("status")
    elif how == "status banana":
        rec["status"] = "banana"
    elif how == "point not an object":
        rec["point"] = [1, 2]
    elif how == "ok without a result":
        rec["result"] = "nothing"
    elif how == "failed without an error":
        rec["status"], rec["error"] = "failed", None
    elif how == "key a number":
        rec["key"] = 42
    elif how == "worker time a boolean":
        rec["worker_time_s"] = True
    elif how == "a JSON array":
        return b"[1, 2, 3]\n"
    elif how == "binary junk":
        return b"\x00\xff\xfe\x89PNG junk\n"
    elif how == "truncated JSON":
        return record[: len(record) // 2] + b"\n"
    return (json.dumps(rec) + "\n").encode()


DAMAGE = ["no status", "status banana", "point not an object", "ok without a result", "failed without an error",
          "key a number", "worker time a boolean", "a JSON array", "binary junk", "truncated JSON"]


@pytest.mark.parametrize("how", DAMAGE)
def test_resuming_a_damaged_store_names_the_skipped_line_and_recomputes_it(how, store_lines, tmp_path, cli):
    path = tmp_path / "map.jsonl"
    path.write_bytes(store_lines[0] + _edit(store_lines[1], how) + store_lines[2])
    code, out, err = cli([*SWEEP, "--store", path, "--resume"])
    assert code == 0, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    m = WARNING.match(lines[0])
    assert m and m.group(1) == str(path) and m.group(2) == "1" and m.group(3).startswith("2 ("), lines[0]
    summary = json.loads(out)["summary"]
    assert summary["reused"] == 2 and summary["computed"] == 1  # the damaged point, recomputed


def test_a_torn_last_line_is_cut_off_without_a_word(store_lines, tmp_path, cli):
    path = tmp_path / "map.jsonl"
    path.write_bytes(store_lines[0] + store_lines[1] + store_lines[2][:30])
    code, out, err = cli([*SWEEP, "--store", path, "--resume"])
    assert code == 0 and err == "", err
    assert json.loads(out)["summary"]["computed"] == 1
    assert all(check_record(json.loads(x)) is None for x in path.read_bytes().splitlines())


@pytest.mark.parametrize("content", [b"\x89PNG\r\n\x1a\n\x00\x00\n\xff\n", b"not a store\nat all\n",
                                     b'{"a": 1}\n'])
def test_a_file_that_is_not_a_store_is_refused(content, tmp_path, cli):
    path = tmp_path / "other.jsonl"
    path.write_bytes(content)
    assert cli.error([*SWEEP, "--store", path, "--resume"]) == "--store"
    assert path.read_bytes() == content  # left as it was


def test_an_existing_store_without_resume_is_refused(store_lines, tmp_path, cli):
    path = tmp_path / "map.jsonl"
    path.write_bytes(b"".join(store_lines))
    assert cli.error([*SWEEP, "--store", path]) == "--store"


def test_reading_lists_each_damaged_line_with_its_number(store_lines, tmp_path):
    path = tmp_path / "map.jsonl"
    path.write_bytes(store_lines[0] + b"\n" + _edit(store_lines[1], "binary junk") + store_lines[2]
                     + _edit(store_lines[2], "status banana"))
    store = JsonlStore(path)
    with pytest.warns(RuntimeWarning, match="skipped 2 damaged lines: 3 \\(not JSON\\), 5 \\('status' is 'banana'"):
        records = list(store.iter_records())
    assert len(records) == 2 and [n for n, _ in store.damaged] == [3, 5]

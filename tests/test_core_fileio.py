"""solver/fileio.py: strict-JSON values and the one atomic write every output goes through."""
import json
import math
import os

import numpy as np
import pytest

from solver.fileio import dumps_json, json_default, json_safe, write_atomic, write_json


def test_json_safe_makes_strict_json():
    data = {"a": np.array([1.0, np.nan, np.inf]), 3: (np.float32(0.5), np.int64(7), -np.inf),
            "m": np.array([[1.0, np.nan]]), "b": np.bool_(True), "s": "x", "n": None}
    out = json_safe(data)
    assert out == {"a": [1.0, None, None], "3": [0.5, 7, None], "m": [[1.0, None]], "b": True, "s": "x", "n": None}
    assert type(out["3"][1]) is int and type(out["b"]) is bool
    assert json.loads(dumps_json(data)) == out
    assert json_safe(math.pi, digits=8) == 3.1415927 and json_safe(np.float32(1 / 3), digits=3) == 0.333


def test_json_default_refuses_what_it_does_not_know():
    assert json.dumps({"x": np.arange(2)}, default=json_default) == '{"x": [0, 1]}'
    with pytest.raises(TypeError, match="not JSON serialisable: object"):
        json.dumps({"x": object()}, default=json_default)


def test_write_atomic_text_bytes_mode_and_folder(tmp_path):
    plain = tmp_path / "plain.txt"
    with open(plain, "w"):
        pass
    target = tmp_path / "new" / "sub" / "out.json"  # the folder is created, as the CLI always did
    write_json(target, {"x": np.array([np.nan, 2.0])})
    assert target.read_text(encoding="utf-8") == '{\n "x": [\n  null,\n  2.0\n ]\n}\n'
    assert os.stat(target).st_mode & 0o777 == os.stat(plain).st_mode & 0o777  # not mkstemp's 0600
    write_atomic(target, b"\x00\x01")
    assert target.read_bytes() == b"\x00\x01"
    write_atomic(target, "Ω")
    assert target.read_bytes() == "Ω".encode("utf-8")
    assert sorted(p.name for p in target.parent.iterdir()) == ["out.json"]


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    target = tmp_path / "out.txt"
    write_atomic(target, "old")

    def refuse(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", refuse)
    with pytest.raises(OSError, match="disk full"):
        write_atomic(target, "new")
    monkeypatch.undo()
    assert target.read_text() == "old" and sorted(p.name for p in tmp_path.iterdir()) == ["out.txt"]
    with pytest.raises(TypeError, match="str or bytes"):
        write_atomic(target, {"not": "text"})
    assert target.read_text() == "old" and sorted(p.name for p in tmp_path.iterdir()) == ["out.txt"]

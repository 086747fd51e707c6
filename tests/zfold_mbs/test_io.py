"""Atomic writers: a failed write leaves the previous file intact and no temp files."""
import json

import numpy as np
import pytest

from zfold_mbs import io


def test_json_roundtrip_converts_numpy_and_nan(tmp_path):
    p = io.write_json(tmp_path / "r.json", {"a": np.float64(1.5), "b": np.arange(3), "c": float("nan")})
    assert json.loads(p.read_text()) == {"a": 1.5, "b": [0, 1, 2], "c": None}


def test_interrupted_write_keeps_old_file(tmp_path):
    target = tmp_path / "x.txt"
    io.write_text(target, "old")
    with pytest.raises(RuntimeError):
        with io.atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("interrupted")
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.txt"]

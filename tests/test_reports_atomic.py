"""Reports are written atomically: a failure midway leaves the old files intact."""

import os

import pytest

from betaverify.report import write_reports


def test_interrupted_write_keeps_previous_files(tmp_path, monkeypatch):
    write_reports(tmp_path, {"a.md": "old a", "b.md": "old b"})
    real_replace = os.replace
    calls = []

    def failing_replace(src, dst):
        calls.append(dst)
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", failing_replace)
    with pytest.raises(OSError):
        write_reports(tmp_path, {"a.md": "new a", "b.md": "new b"})
    monkeypatch.setattr(os, "replace", real_replace)
    assert (tmp_path / "a.md").read_text() == "old a" and (tmp_path / "b.md").read_text() == "old b"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.md", "b.md"], "temporary files left behind"


def test_unwritable_folder_raises(tmp_path):
    target = tmp_path / "file"
    target.write_text("x")
    with pytest.raises(OSError):
        write_reports(target / "sub", {"a.md": "x"})

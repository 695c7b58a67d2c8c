"""All outputs of a run appear together or not at all."""

from __future__ import annotations

import os

import pytest

from glidermission.files import write_all


def test_a_failing_writer_leaves_no_file_and_no_folder(tmp_path):
    out = tmp_path / "out"

    def boom(path):
        path.write_text("half")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        write_all(out, [("a.json", lambda p: p.write_text("{}")), ("b.bin", boom)])
    assert not out.exists()


def test_an_existing_folder_keeps_its_other_files(tmp_path):
    (tmp_path / "keep.txt").write_text("mine")
    with pytest.raises(RuntimeError):
        write_all(tmp_path, [("a.json", lambda p: (_ for _ in ()).throw(RuntimeError("x")))])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.txt"]
    written = write_all(tmp_path, [("a.json", lambda p: p.write_text("{}"))])
    assert written == [tmp_path / "a.json"] and (tmp_path / "a.json").read_text() == "{}"
    mask = os.umask(0)
    os.umask(mask)
    assert (tmp_path / "a.json").stat().st_mode & 0o777 == 0o666 & ~mask  # as a plain open() makes it

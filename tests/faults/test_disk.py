"""A full disk or an unwritable output while a checkpoint or dataset is written: the previous
file stays intact, no temporary file is left, and the error names the file and the cause."""

from __future__ import annotations

import errno
import resource
import signal

import pandas as pd
import pytest
import torch
from faultlib import assert_one_line_error, gcpo, tiny_checkpoint

from gcpo_cli.errors import OutputError
from gcpo_cli.rl.checkpoint import load_checkpoint, save_checkpoint


def _disk_full_after(nbytes: int):
    """A writer that puts ``nbytes`` on disk, then fails as a full disk does."""

    def write(obj, f, *args, **kwargs):
        with open(f, "wb") as handle:
            handle.write(b"\0" * nbytes)
        raise OSError(errno.ENOSPC, "No space left on device")

    return write


def test_checkpoint_write_on_a_full_disk_keeps_the_previous_one(tmp_path, monkeypatch):
    path = tiny_checkpoint(tmp_path / "last.pt")
    before = path.read_bytes()
    payload = load_checkpoint(path)
    monkeypatch.setattr(torch, "save", _disk_full_after(4096))
    with pytest.raises(OutputError, match=r"last\.pt: No space left on device"):
        save_checkpoint(path, payload["trainer"], payload["arch"], payload["config"], {})
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["last.pt"]  # the partial temporary is gone


def test_dataset_write_on_a_full_disk_keeps_the_previous_one(tmp_path, monkeypatch):
    from gcpo_cli.reference.dataset import columns, write_dataset

    path = tmp_path / "ref.parquet"
    table = pd.DataFrame([[0.0] * len(columns())], columns=columns())
    write_dataset(path, table, {"robot_digest": "x"})
    before = path.read_bytes()
    monkeypatch.setattr(pd.DataFrame, "to_parquet", lambda self, p, **k: _disk_full_after(10)(0, p))
    with pytest.raises(OutputError, match=r"ref\.parquet: No space left on device"):
        write_dataset(path, table, {"robot_digest": "y"})
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ref.json", "ref.parquet"]


def _file_size_limit(nbytes: int):
    def limit() -> None:  # in the child: a real EFBIG from the kernel past nbytes
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (nbytes, nbytes))

    return limit


def test_gen_reference_past_the_file_size_limit_fails_on_one_line(tmp_path):
    """A real kernel write error (RLIMIT_FSIZE, as a quota would give) in a real CLI run."""
    previous = tmp_path / "data" / "reference" / "trot.parquet"
    previous.parent.mkdir(parents=True)
    previous.write_bytes(b"the previous dataset")
    res = gcpo(
        "gen-reference",
        "debug=smoke",
        "actuator=sea",
        cwd=tmp_path,
        preexec_fn=_file_size_limit(256 * 1024),
    )
    line = assert_one_line_error(res, "could not write data/reference/trot.parquet: ", 1)
    assert "File too large" in line
    assert previous.read_bytes() == b"the previous dataset"
    assert [p.name for p in previous.parent.iterdir()] == ["trot.parquet"]


def test_an_output_directory_that_cannot_be_made_fails_on_one_line(tmp_path):
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "reference").write_text("a file where the folder should be")
    res = gcpo("gen-reference", "debug=smoke", "actuator=sea", cwd=tmp_path)
    assert_one_line_error(res, "could not write data/reference/trot.parquet", 1)

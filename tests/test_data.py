"""jsph.data: the reference data ships with the package, each folder with its source."""

import numpy as np
import pytest

from jsph import data


def test_every_shipped_file_is_described_and_reads():
    readme = (data.ROOT / "README.md").read_text()
    files = sorted(data.ROOT.rglob("*.csv"))
    assert len(files) >= 7
    for f in files:
        assert f.parent.name + "/" in readme and f.name in readme, f
        table = np.genfromtxt(f, delimiter=",", names=True)
        assert table.size > 0 and np.all(np.isfinite(table[table.dtype.names[0]]))
    assert "Koshizuka" in readme and "Briggs" in readme and "licence" in readme.lower()


def test_a_missing_reference_is_an_error():
    with pytest.raises(FileNotFoundError, match="no_such_case/front.csv"):
        data.path("no_such_case/front.csv")

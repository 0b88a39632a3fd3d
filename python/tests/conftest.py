from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def root() -> Path:
    return ROOT


@pytest.fixture
def paper_path() -> Path:
    return ROOT / "scenarios" / "paper.toml"


def columns(table) -> dict[str, np.ndarray]:
    """A pyarrow Table's columns as numpy arrays, by name."""
    return {name: table.column(name).to_numpy() for name in table.column_names}

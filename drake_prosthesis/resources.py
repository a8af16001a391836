"""Files that ship with the package: the models (SDF, ``package.xml``), the scenario and study
files, and the trained models and grasp database. All three folders are package data, so an
installed wheel finds them as a checkout does (a test installs the wheel and looks).
"""

from __future__ import annotations

from pathlib import Path

from drake_prosthesis.errors import UserError

_HERE = Path(__file__).resolve().parent


def models_dir() -> Path:
    """``drake_prosthesis/models/``: hand, object and table SDFs and the ``package.xml`` that
    resolves ``package://drake_prosthesis/...`` URIs."""
    return _HERE / "models"


def data_dir() -> Path:
    """``drake_prosthesis/data/``: the shipped trained models (postural model, palm-camera CNN)
    and the human grasp database."""
    return _HERE / "data"


def diagrams_dir() -> Path:
    """``drake_prosthesis/diagrams/``: the bundled scenario files, and ``studies/`` for studies."""
    return _HERE / "diagrams"


def bundled_scenarios() -> list[str]:
    """Names of the bundled scenario files (``default``, ``sac_tomato_soup_can``, ...)."""
    return sorted(p.stem for p in diagrams_dir().glob("*.yaml"))


def bundled_studies() -> list[str]:
    """Names of the bundled study files (``default_study``, ``thesis_study``)."""
    return sorted(p.stem for p in (diagrams_dir() / "studies").glob("*.yaml"))


def resolve_file(name_or_path: str | Path, kind: str = "scenario") -> Path:
    """A file a user named: an existing path, else a bundled file of that name.

    ``kind`` is ``scenario`` (``diagrams/NAME.yaml``) or ``study``
    (``diagrams/studies/NAME.yaml``). Raises UserError listing the bundled names.
    """
    path = Path(name_or_path)
    if path.exists():
        return path
    folder = diagrams_dir() if kind == "scenario" else diagrams_dir() / "studies"
    for candidate in (folder / path.name, folder / f"{path.name}.yaml"):
        if candidate.is_file():
            return candidate
    names = bundled_scenarios() if kind == "scenario" else bundled_studies()
    raise UserError(f"{kind} file not found: {name_or_path} (bundled {kind}s: {', '.join(names)})")

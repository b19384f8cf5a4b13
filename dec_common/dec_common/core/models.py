"""Find a node's model file, or fail at start-up saying where it looked and how to get it."""

from pathlib import Path

from ament_index_python.packages import get_package_share_directory

from dec_common.core.startup_error import StartupError


def resolve_model(package: str, name: str, parameter: str, how_to_get: str) -> Path:
    """An absolute `name` as it is; a bare file name in the package's models/ folder."""
    path = Path(name)
    if not path.is_absolute():
        path = Path(get_package_share_directory(package)) / 'models' / name
    if not path.exists():
        raise StartupError(f"model '{name}' (parameter '{parameter}') not found at {path}; "
                           f"{how_to_get}")
    return path

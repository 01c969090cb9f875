"""Look-ups in the ament prefixes (AMENT_PREFIX_PATH): packages, executables, interface files."""
import os
import pathlib


def prefixes() -> list[pathlib.Path]:
    return [pathlib.Path(p) for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]


def packages() -> dict[str, pathlib.Path]:
    """Package name -> prefix, from the ament resource index (first prefix wins)."""
    found = {}
    for prefix in prefixes():
        index = prefix / 'share' / 'ament_index' / 'resource_index' / 'packages'
        if index.is_dir():
            for marker in index.iterdir():
                found.setdefault(marker.name, prefix)
    return found


def executables(package: str) -> list[str]:
    prefix = packages().get(package)
    if prefix is None:
        raise LookupError(f"package '{package}' not found")
    lib = prefix / 'lib' / package
    if not lib.is_dir():
        return []
    return sorted(f.name for f in lib.iterdir() if f.is_file() and os.access(f, os.X_OK))


def executable_path(package: str, name: str) -> pathlib.Path:
    if name not in executables(package):
        raise LookupError(f"no executable '{name}' in package '{package}'")
    return packages()[package] / 'lib' / package / name


def interface_file(package: str, kind: str, name: str) -> pathlib.Path:
    prefix = packages().get(package)
    if prefix is None:
        raise LookupError(f"package '{package}' not found")
    path = prefix / 'share' / package / kind / f'{name}.{kind}'
    if not path.is_file():
        raise LookupError(f"unknown interface '{package}/{kind}/{name}'")
    return path

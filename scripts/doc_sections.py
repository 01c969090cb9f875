"""The sections of docs/RESULTS.md that their own make targets write (`make hardware`, `make
precision`): each between `<!-- NAME:begin -->` and `<!-- NAME:end -->`, spliced in place, and
kept by results_doc.py when it regenerates the rest of the file."""
from __future__ import annotations

import argparse
import pathlib

REPO = pathlib.Path(__file__).resolve().parents[1]


def markers(name: str) -> tuple[str, str]:
    return f'<!-- {name}:begin -->', f'<!-- {name}:end -->'


def splice(doc: str, new: str, name: str) -> str:
    """`doc` with its section `name` replaced by `new` (appended when it has none)."""
    begin, end = markers(name)
    if begin in doc and end in doc:
        head, rest = doc.split(begin, 1)
        return head + new.rstrip('\n') + rest.split(end, 1)[1]
    return doc.rstrip('\n') + '\n\n' + new


def kept(old: str, name: str) -> str | None:
    """The section `name` of an old document (markers included), None when it has none."""
    begin, end = markers(name)
    if begin not in old or end not in old:
        return None
    return old[old.index(begin):old.index(end) + len(end)] + '\n'


def write_section(name: str, section, description: str) -> int:
    """The command line of a section's script: `section(folder)` from --dir into --doc."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument('--dir', default=f'out/{name}')
    parser.add_argument('--doc', default=str(REPO / 'docs' / 'RESULTS.md'))
    args = parser.parse_args()
    doc = pathlib.Path(args.doc)
    doc.write_text(splice(doc.read_text(), section(pathlib.Path(args.dir)), name))
    print(f'wrote the {name} section of {doc}')
    return 0

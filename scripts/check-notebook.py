"""Executes a notebook with nbclient and compares its outputs with the committed ones.

    python scripts/check-notebook.py docs/notebooks/quickstart.ipynb [--write]

Text outputs (streams, text/plain, text/html) must be equal after masking what varies from run
to run: wall-clock times ("0.21 s", "wall_time_s": ...) and object addresses. Images are
compared by presence and type only (PNG bytes depend on the matplotlib build). With --write the
executed notebook replaces the committed one (after a deliberate change)."""

import copy
import re
import sys
from pathlib import Path

import nbformat
from nbclient import NotebookClient

MASKS = [
    (re.compile(r"(wall[_ ]time[_a-z]*\W+)[0-9.eE+-]+"), r"\1<masked>"),
    (re.compile(r"\b[0-9]+(\.[0-9]+)? ?(s|ms) (of )?wall\b"), "<masked> wall"),
    (re.compile(r"took [0-9.]+ ?s"), "took <masked> s"),
    (re.compile(r"0x[0-9a-f]{6,}"), "0x<masked>"),
]


def mask(text):
    for pattern, repl in MASKS:
        text = pattern.sub(repl, text)
    return text


def outputs(nb):
    """Per code cell: a list of (kind, content) with the varying parts masked."""
    cells = []
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        out = []
        for o in cell.get("outputs", []):
            if o.output_type == "stream":
                out.append((o.name, mask(o.text)))
            elif o.output_type in ("execute_result", "display_data"):
                for mime, data in sorted(o.data.items()):
                    if mime.startswith("image/"):
                        out.append((mime, "<image>"))
                    else:
                        text = data if isinstance(data, str) else "".join(data)
                        out.append((mime, mask(text)))
            elif o.output_type == "error":
                out.append(("error", f"{o.ename}: {o.evalue}"))
        cells.append(out)
    return cells


def main():
    path = Path(sys.argv[1])
    write = "--write" in sys.argv[2:]
    committed = nbformat.read(path, as_version=4)
    nb = copy.deepcopy(committed)
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs = []
            cell.execution_count = None
    NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}).execute()
    for cell in nb.cells:
        cell.metadata.pop("execution", None)
    if write:
        nbformat.write(nb, path)
        print(f"wrote {path}")
        return 0
    want, got = outputs(committed), outputs(nb)
    bad = 0
    for i, (w, g) in enumerate(zip(want, got)):
        if w != g:
            bad += 1
            print(f"code cell {i}: outputs differ\n  committed: {w!r}\n  executed:  {g!r}")
    if len(want) != len(got):
        bad += 1
        print(f"{len(want)} code cells committed, {len(got)} executed")
    if bad:
        print(f"{path}: {bad} cell(s) differ from the committed notebook; if the change is deliberate, "
              f"rerun with --write and commit the result")
        return 1
    print(f"{path}: {len(got)} code cells executed, outputs equal the committed notebook")
    return 0


if __name__ == "__main__":
    sys.exit(main())

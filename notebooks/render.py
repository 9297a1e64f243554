"""Renders the executed notebooks into ``docs/notebooks/``: one Markdown page per notebook
with its text, code, printed output and figures (PNG files beside the page), so they read
where a notebook viewer is not at hand.

Run from the repository root:

    python notebooks/render.py --execute notebooks/NAME.ipynb   # execute in place (laptop size), render
    python notebooks/render.py                                  # render every notebook that has outputs

``--execute`` runs the notebook with nbclient at ``JSPH_NOTEBOOK_SIZE`` (default ``laptop``)
in a scratch folder and saves it with its outputs. Needs nbformat and nbclient
(``pip install -e '.[test]'``).
"""

from __future__ import annotations

import base64
import sys
from pathlib import Path

import nbformat

HERE = Path(__file__).resolve().parent
DOCS = HERE.parent / "docs" / "notebooks"


def render(path: Path, out_dir: Path = DOCS) -> Path | None:
    """Writes ``out_dir/NAME.md`` (and its figures) from an executed notebook; None if the
    notebook has no outputs (not executed)."""
    nb = nbformat.read(path, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    if not any(c.get("outputs") for c in code):
        return None
    out_dir.mkdir(parents=True, exist_ok=True)
    stem = path.stem
    for old in out_dir.glob(f"{stem}_*.png"):
        old.unlink()
    lines = [f"<!-- rendered from notebooks/{path.name} by notebooks/render.py; do not edit -->", ""]
    n_fig = 0
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            lines += [cell.source, ""]
            continue
        if cell.cell_type != "code":
            continue
        lines += ["```python", cell.source, "```", ""]
        for o in cell.get("outputs", []):
            if o.output_type == "stream":
                lines += ["```", o.text.rstrip(), "```", ""]
            elif o.output_type in ("display_data", "execute_result"):
                data = o.get("data", {})
                if "image/png" in data:
                    n_fig += 1
                    name = f"{stem}_{n_fig}.png"
                    (out_dir / name).write_bytes(base64.b64decode(data["image/png"]))
                    lines += [f"![{stem}, figure {n_fig}]({name})", ""]
                elif "text/plain" in data:
                    lines += ["```", data["text/plain"].rstrip(), "```", ""]
            elif o.output_type == "error":
                lines += ["```", f"{o.ename}: {o.evalue}", "```", ""]
    page = out_dir / f"{stem}.md"
    page.write_text("\n".join(lines).rstrip() + "\n")
    return page


def execute(path: Path) -> None:
    """Executes the notebook in place, outputs saved, its files written to a scratch folder."""
    import tempfile

    from nbclient import NotebookClient

    nb = nbformat.read(path, as_version=4)
    with tempfile.TemporaryDirectory() as scratch:
        NotebookClient(nb, timeout=7200, kernel_name="python3", resources={"metadata": {"path": scratch}}).execute()
    nbformat.write(nb, path)


def main(argv: list[str]) -> int:
    run = "--execute" in argv
    paths = [Path(a) for a in argv if a != "--execute"] or sorted(HERE.glob("*.ipynb"))
    for p in paths:
        if run:
            execute(p)
        page = render(p)
        print(f"{p}: {page if page else 'not executed (no outputs), skipped'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

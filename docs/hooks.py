"""mkdocs hooks: the pages that live elsewhere in the repository join the site.

* ``README.md`` is the site's home page (``index.md``), its links to ``docs/pages/*.md`` and to
  ``assets/`` rewritten to where those files are in the site;
* ``assets/README.md`` (the modelling choices and their sources) is ``modelling.md``;
* ``assets/media/`` is ``media/`` and the reports' figures ``assets/reports/**/figures/*.png``
  are ``reports/…``, so pages show them without copies in ``docs/``.
"""

from __future__ import annotations

import re
from pathlib import Path

from mkdocs.structure.files import File

ROOT = Path(__file__).resolve().parent.parent
ASSETS = ROOT / "assets"


def _generated(files, config, src_uri: str, path: Path) -> None:
    files.append(File.generated(config, src_uri, abs_src_path=str(path)))


def on_files(files, config):
    _generated(files, config, "index.md", ROOT / "README.md")
    _generated(files, config, "modelling.md", ASSETS / "README.md")
    for path in sorted((ASSETS / "media").iterdir()):
        if path.is_file():
            _generated(files, config, f"media/{path.name}", path)
    for path in sorted((ASSETS / "reports").rglob("figures/*.png")):
        _generated(files, config, f"reports/{path.relative_to(ASSETS / 'reports').as_posix()}", path)
    return files


def on_page_markdown(markdown, page, config, files):
    if page.file.src_uri == "index.md":  # the README: its links are relative to the repository's root
        markdown = re.sub(r"\]\(docs/pages/", "](", markdown)
        markdown = markdown.replace("](assets/README.md)", "](modelling.md)")
        markdown = markdown.replace("](assets/media/", "](media/").replace("](assets/reports/", "](reports/")
    return markdown

"""The README is a front door and the documentation site builds: the README's length and parts,
its tables and the site's generated from the reports and the code and current, the site built
strictly with every link, figure and anchor of every page resolving, the quick start run."""

import html.parser
import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text()


def test_the_readme_is_a_front_door():
    lines = README.splitlines()
    assert len(lines) <= 300, f"README.md has {len(lines)} lines; results and history belong in docs/"
    headings = [line for line in lines if line.startswith("## ")]
    for part in ("## Two commands", "## Python quick start", "## The headline", "## The tasks at a glance",
                 "## The rungs at a glance", "## Documentation"):
        assert part in headings, part
    assert "bash scripts/main.sh" in README and "bash scripts/test.sh" in README
    assert README.count("![") >= 1  # one picture
    quick = re.search(r"## Python quick start\n\n```python\n(.*?)```", README, re.S).group(1)
    assert len(quick.strip().splitlines()) <= 15
    assert "Results" not in headings and "round" not in "\n".join(headings).lower()


def test_the_generated_tables_are_current():
    out = subprocess.run([sys.executable, str(ROOT / "scripts" / "update_docs.py"), "--check"],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
    for block in ("headline", "rungs"):
        body = README.split(f"<!-- generated: {block} -->")[1].split(f"<!-- end: {block} -->")[0]
        assert body.count("\n|") >= 4, block  # a table, filled in


@pytest.mark.slow
def test_the_readme_quick_start_runs(tmp_path):
    quick = re.search(r"## Python quick start\n\n```python\n(.*?)```", README, re.S).group(1)
    assert "EvalProtocol(episodes=200)" in quick
    quick = quick.replace("EvalProtocol(episodes=200)", "EvalProtocol(episodes=40)")  # the same code, fewer episodes
    out = subprocess.run([sys.executable, "-c", quick], capture_output=True, text=True, cwd=tmp_path,
                         env={**os.environ, "PYTHONWARNINGS": "error::DeprecationWarning"})
    assert out.returncode == 0, out.stderr
    printed = out.stdout.splitlines()
    assert printed[0].startswith("final distance") and printed[1].startswith("default ")
    assert float(printed[1].split()[1].rstrip("%")) > 90  # the shipped policy on default physics


class _Links(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.links, self.ids = [], set()

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if "id" in attrs:
            self.ids.add(attrs["id"])
        for key in ("href", "src"):
            if attrs.get(key):
                self.links.append(attrs[key])


@pytest.mark.skipif(importlib.util.find_spec("mkdocs") is None, reason="the docs extra is not installed")
def test_the_site_builds_strictly_and_every_link_resolves(tmp_path):
    site = tmp_path / "site"
    out = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(ROOT / "docs" / "mkdocs.yml"),
                          "-d", str(site)], capture_output=True, text=True,
                         env={**os.environ, "NO_MKDOCS_2_WARNING": "1"})
    assert out.returncode == 0, out.stderr[-3000:]
    pages = {path: _parse(path) for path in site.rglob("*.html") if path.name != "404.html"}  # (404: site-absolute links)
    assert len(pages) >= 11
    broken = []
    for page, parsed in pages.items():
        for link in parsed.links:
            url = urlparse(link)
            if url.scheme or link.startswith("//") or link.startswith("mailto:"):
                continue
            target = page if not url.path else (page.parent / unquote(url.path)).resolve()
            if target.is_dir():
                target = target / "index.html"
            if not target.exists():
                broken.append(f"{page.relative_to(site)}: {link}")
            elif url.fragment and target.suffix == ".html":
                ids = pages[target].ids if target in pages else _parse(target).ids
                if unquote(url.fragment) not in ids:
                    broken.append(f"{page.relative_to(site)}: {link} (no such anchor)")
    assert not broken, broken
    api = (site / "api" / "index.html").read_text()
    assert "ContinuumEnv" in api and "evaluate_policy" in api  # the reference is generated


def _parse(path: Path) -> _Links:
    parser = _Links()
    parser.feed(path.read_text(errors="replace"))
    return parser


def _readme_commands() -> list[list[str]]:
    """The ``continuum-mj`` command lines of the README's shell blocks (comments dropped, the
    placeholders and optional brackets filled in as a reader would)."""
    commands = []
    for block in re.findall(r"```bash\n(.*?)```", README, re.S):
        for line in block.splitlines():
            line = line.split("#")[0].strip()
            if line.startswith("continuum-mj "):
                line = re.sub(r"\[([^\]]*)\]", "", line).replace("RUN_OR_shipped", "shipped")
                line = line.replace("NAME=RUN,RUN,RUN", "ddpg=shipped").replace("...", "")
                commands.append(line.split()[1:])
    return commands


def test_every_readme_command_is_one_the_cli_takes():
    from continuum_mj.cli import build_parser

    commands = _readme_commands()
    assert len(commands) >= 9
    parser = build_parser()
    for args in commands:
        parser.parse_args(args)  # argparse exits on an unknown command or option


def test_the_one_minute_command_runs(tmp_path):
    (gap,) = [args for args in _readme_commands() if args[:2] == ["gap", "shipped"] and "--out" in args]
    args = [a for a in gap]
    args[args.index("--episodes") + 1] = "4"  # the same command, on fewer and shorter episodes
    args[args.index("--out") + 1] = str(tmp_path / "first")
    out = subprocess.run([sys.executable, "-m", "continuum_mj.cli", *args, "--horizon", "20"], capture_output=True,
                         text=True, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "mujoco:realistic" in (tmp_path / "first" / "gap.md").read_text()
    assert (tmp_path / "first" / "figures" / "gap.png").is_file()

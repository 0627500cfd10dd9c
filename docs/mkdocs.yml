# The documentation site: `pip install -e ".[docs]"`, then `mkdocs build -f docs/mkdocs.yml`
# (or `mkdocs serve -f docs/mkdocs.yml`).  tests/test_docs.py builds it strictly and checks that
# every link and figure of every page resolves.
site_name: continuum_mj
site_description: A benchmark for learned control of continuum robots, kinematic and MuJoCo
docs_dir: pages
site_dir: site
strict: true
theme:
  name: material
  features: [navigation.sections, content.code.copy]
hooks:
  - hooks.py
nav:
  - Home: index.md
  - The robot: robot.md
  - Modelling choices: modelling.md
  - Environments and tasks: environments.md
  - The evaluation protocol: protocol.md
  - The leaderboard: leaderboard.md
  - Results: results.md
  - Research log: research-log.md
  - Benchmarks: benchmarks.md
  - Architecture: architecture.md
  - API reference: api.md
markdown_extensions:
  - tables
  - toc:
      permalink: true
  - admonition
  - pymdownx.superfences
validation:
  links:
    not_found: warn
    anchors: warn
    absolute_links: info
    unrecognized_links: info
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [..]
          options:
            docstring_style: null
            show_source: false
            show_root_heading: true
            members_order: source

# the manual (docs/*.md) as a site: `make docs` builds it with --strict into build/site
site_name: armrank
site_description: Controllability and observability of robotic arms, three techniques of Rubio et al. (2022) and an exact reference
docs_dir: docs
site_dir: build/site
theme:
  name: material
  features: [navigation.sections, content.code.copy]
nav:
  - Home: index.md
  - Command line: cli.md
  - Terminal UI: tui.md
  - Presets: presets.md
  - Spec format: spec.md
  - What each technique computes: techniques.md
  - Reports: reports.md
  - Which motors, which sensors: placement.md
  - Sweeps: sweeps.md
  - Notebooks and python-control: notebooks.md
  - Robots from URDF: urdf.md
  - Robots from MuJoCo (MJCF): mjcf.md
  - JSON schema: json.md
  - Errors and limits: errors.md
  - How the code is laid out: layout.md
  - Python API: api.md
markdown_extensions:
  - tables
  - toc:
      permalink: true
  - admonition
  - pymdownx.highlight
  - pymdownx.superfences
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: sphinx
            show_signature_annotations: true
            separate_signature: true
validation:
  links:
    # README.md and bench/results/ live outside docs/ (links for a reader of the repository, which
    # tests/test_docs.py checks resolve, anchors too); every other link problem still fails --strict
    not_found: info

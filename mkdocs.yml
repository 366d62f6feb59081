# The documentation site: `make docs` (mkdocs build --strict: any warning fails the build).
# Material for MkDocs because the pages are plain Markdown, written like the README and readable
# on GitHub as they are; mkdocstrings[python] because the API reference is then the docstrings
# themselves (reST fields, as the package writes them), so it cannot drift from the code.
site_name: microbot_rl
site_description: Hierarchical deep RL navigation of Brownian microrobots in 3-D blood vessels
docs_dir: docs
exclude_docs: |
  hooks.py
  griffe_roles.py
site_dir: site
strict: true
validation:   # every link and anchor must resolve (strict turns these warnings into errors)
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
theme:
  name: material
  features: [navigation.sections, navigation.top, content.code.copy, search.highlight]
  palette:
    primary: red
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
hooks:
  - docs/hooks.py
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            extensions: [docs/griffe_roles.py:SphinxRoles]
            docstring_style: sphinx
            show_source: false
            show_if_no_docstring: true
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            merge_init_into_class: true
            show_signature_annotations: true
            separate_signature: true
            heading_level: 2
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Reproducing the paper: reproducing.md
  - Training your own policy: training.md
  - Bringing your own vessel: your-vessel.md
  - Vascular network format: network_format.md
  - Going somewhere in a network: networks.md
  - The world and its physics: world.md
  - Baselines and metrics: metrics.md
  - SB3, the RL Zoo and Gymnasium: ecosystem.md
  - Configuration: config.md
  - What was tried: what-was-tried.md
  - Benchmarks: benchmarks.md
  - Results: results.md
  - API reference:
      - api/index.md
      - api/world.md
      - api/nav.md
      - api/control.md
      - api/evaluation.md
      - api/experiments.md
      - api/base.md

# The documentation site: `mkdocs build --strict` (run by .ci/run; the extra `docs` installs it).
site_name: caging-as-a-service
site_description: Exact two- and three-finger caging of polygons and polyhedra
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
  # No web fonts: the site is built and read without a network.
  font: false
hooks:
  - docs/hooks/openapi_page.py
exclude_docs: |
  hooks/
  *.py
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 2
            members_order: source
            filters: ["!^_"]
validation:
  nav:
    omitted_files: warn
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
nav:
  - Home: index.md
  - Solvers:
      - Two fingers, 2D: planar.md
      - Fingers anywhere, discs: fingers.md
      - Fingers inside a hole: holes.md
      - Stretching cages: stretch.md
      - Two fingers, 3D: spatial.md
      - One numbering: numbering.md
      - From a scan to a grasp plan: scan.md
      - Three fingers: robust3.md
      - Drawings, viewer, progress: drawings.md
  - Service:
      - The HTTP service: service.md
      - HTTP API: http-api.md
      - Settings: settings.md
      - Operations: operations.md
      - Deployment: deployment.md
  - How and why:
      - Design notes: design.md
      - Decisions: decisions.md
      - Verification: verification.md
      - Benchmarks: benchmarks.md
      - Performance: performance.md
      - Dependencies: dependencies.md
  - Python API:
      - solver: reference/solver.md
      - solver.planar: reference/planar.md
      - solver.spatial: reference/spatial.md
      - solver.robust3: reference/robust3.md
      - solver.drawing: reference/drawing.md
      - schemas: reference/schemas.md
      - service: reference/service.md
      - caging_cli: reference/cli.md

# Documentation site: mkdocs build --strict (into site/); sources in docs/ (docs/index.md, "About
# these docs", says why MkDocs). Tutorials are executed during the build by mkdocs-gallery.
site_name: endoforce
site_description: Mechanics of clathrin-mediated endocytosis in yeast
repo_name: endoforce
docs_dir: docs
site_dir: site
strict: true
validation:  # with strict, a broken link or anchor fails the build
  links:
    not_found: warn
    anchors: warn
    unrecognized_links: warn
not_in_nav: |
  /generated/tutorials/mg_execution_times.md
exclude_docs: |
  /_ext/
  /tutorials/

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight

extra_javascript:
  - javascripts/mathjax.js
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js

hooks:
  - docs/_ext/hooks.py

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.superfences:
      custom_fences:
        - name: math
          class: arithmatex
          format: !!python/object/apply:pymdownx.arithmatex.arithmatex_fenced_format
            kwds:
              mode: generic
              tag: pre
  - pymdownx.highlight
  - pymdownx.details

plugins:
  - search
  - gallery:
      examples_dirs: docs/tutorials
      gallery_dirs: docs/generated/tutorials
      filename_pattern: "/tut"
      within_subsection_order: FileNameSortKey
      image_scrapers: ["endoforce_scraper"]
      abort_on_example_error: true
      download_all_examples: false
      show_memory: false
      matplotlib_animations: false
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            docstring_options:
              warn_unknown_params: false
              warn_missing_types: false
            extensions:
              - docs/_ext/griffe_endoforce.py:EndoforceDocstrings
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            heading_level: 2
            members_order: source
            filters: ["!^_"]
            merge_init_into_class: true
            separate_signature: true
            show_signature_annotations: true
            signature_crossrefs: false
            show_if_no_docstring: false
            show_symbol_type_heading: true
            show_symbol_type_toc: true

nav:
  - Home: index.md
  - Model: model.md
  - Architecture: architecture.md
  - Stages:
      - Cell wall: wall.md
      - Actin growth: growth.md
      - Growth inversion: inversion.md
      - Calibration: calibration.md
      - Studies: studies.md
      - Referee's checks: referee.md
      - Membranes of any depth: anydepth.md
      - The network at depth: deepnetwork.md
      - 3D inputs: surfaces.md
  - Tutorials: generated/tutorials
  - API reference:
      - api/index.md
      - Base:
          - endoforce: api/endoforce.md
          - params: api/params.md
          - results: api/results.md
          - newton: api/newton.md
      - endoforce.forces:
          - tracings: api/tracings.md
          - surfaces: api/surfaces.md
          - profile: api/profile.md
          - shape: api/shape.md
          - meridian: api/meridian.md
          - membrane: api/membrane.md
          - coat: api/coat.md
          - wall: api/wall.md
          - envelope: api/envelope.md
          - balance: api/balance.md
          - bootstrap: api/bootstrap.md
          - forces.stage: api/forces_stage.md
          - estimates: api/estimates.md
      - endoforce.shapes: api/shapes.md
      - endoforce.actin: api/actin.md
      - endoforce.inverse: api/inverse.md
      - endoforce.study: api/study.md
      - endoforce.app:
          - stages: api/stages.md
          - pipeline: api/pipeline.md
          - sites: api/sites.md
          - files: api/files.md
          - plots: api/plots.md
  - CLI reference: cli.md

site_name: surfwalk
site_description: Smooth, ground-hugging locomotion over any triangle surface, in Python.
docs_dir: docs
site_dir: site
strict: true
nav:
  - Home: index.md
  - Conventions: CONVENTIONS.md
  - Architecture: ARCHITECTURE.md
  - API reference: reference.md
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
hooks:
  - tools/mkdocs_hooks.py
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.arithmatex:
      generic: true
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_root_heading: true
            show_root_full_path: false
            show_source: false
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            heading_level: 3
            filters: ["!^_"]
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

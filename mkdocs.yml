# The documentation site: `pip install -e ".[docs]"`, then `mkdocs build --strict` (writes site/) or
# `mkdocs serve`. docs/ is the source; the built site is not committed.
site_name: mops
site_description: Multi-objective min-max tuning of flight control laws over model cases
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features: [navigation.sections, navigation.indexes, content.code.copy, search.highlight]
  font: false   # no web fonts: the site reads offline
  palette:
    scheme: default
markdown_extensions:
  - admonition
  - tables
  - toc: {permalink: true}
  - attr_list
  - pymdownx.superfences
  - pymdownx.details
validation:
  nav: {omitted_files: info, not_found: warn, absolute_links: warn}   # a page outside nav is still built
  links: {not_found: warn, anchors: warn, absolute_links: warn, unrecognized_links: warn}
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
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
hooks:
  - docs/gen_reference.py   # refuses a build whose committed generated pages (commands, criteria, solver options) are stale
exclude_docs: |
  *.py
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Concepts:
      - concepts.md
      - Criteria glossary: criteria.md
      - Architecture: architecture.md
  - Tutorials:
      - Your first set-up: setup-guide.md
      - Exploring a run: explore.md
      - Your own aircraft: models/aircraft-interface.md
      - An aircraft from JSBSim: models/jsbsim.md
  - Using mops:
      - Running a job: running.md
      - Worst-case search: worst-case.md
      - Assessment: assess.md
      - Regression of tuned designs: regress.md
      - Solvers: solvers.md
      - Solver options: solver-options.md
      - Simulation-scale runs: simulation-scale.md
  - Applications:
      - Flutter damping: flutter.md
      - SCA: sca.md
      - Lateral SCA on the 737: b737.md
      - Autoland: autoland-results.md
      - Autoland set-ups: autoland-setups.md
      - Rare events: rare-events.md
      - Robustness (mu): robustness.md
  - Models:
      - RCAM: models/rcam.md
      - Autoland environment: models/autoland.md
      - Flutter section: models/flutter.md
      - Boeing 737 (JSBSim): models/737.md
      - Boeing 787-8 (JSBSim): models/787-8.md
      - Airbus A320 (JSBSim): models/A320.md
      - McDonnell Douglas MD-11 (JSBSim): models/MD11.md
      - Boeing 747 (JSBSim): models/B747.md
      - Bombardier Global 5000 (JSBSim): models/global5000.md
  - Reference:
      - Run file: run-file.md
      - Run folder: run-folder.md
      - Commands: commands.md
      - API, engine: api/engine.md
      - API, plug-ins: api/plugins.md
      - API, criteria: api/criteria.md
      - Benchmarks: benchmarks.md
      - References: references.md
  - Development:
      - Testing: testing.md
      - Library notes: stack.md

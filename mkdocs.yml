site_name: mjland
site_description: A quadrotor landing on a moving deck by its downward camera, simulated in MuJoCo; the paper's event-triggered Koopman MPC (ETAC) and beyond
docs_dir: docs
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.details
  - md_in_html
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            show_submodules: false
            members_order: source
            filters: ["!^_"]
            heading_level: 2
validation:
  nav:
    omitted_files: warn
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    absolute_links: warn
    unrecognized_links: warn
    anchors: warn
# docs/ also holds the scripts that measure what the pages say, the sweeps' specs and rows, and
# the compare's run folders: files, not pages (the pages link to some; they are copied as they are).
exclude_docs: |
  /compare/runs/
  /sweeps/*/results/
# The campaigns' and scripts' own generated pages: reached from the pages' links (or copied into
# them as tables), not from the menu.
not_in_nav: |
  /compare/
  /sweeps/
  /vision_camera_faults.md
  /at_sea_tilt_demand*.md
nav:
  - Home: index.md
  - Getting started: getting_started.md
  - Concepts:
      - Overview: concepts.md
      - The loop and the contracts: architecture.md
      - The world: world.md
      - The sensors and the failsafe: failsafe.md
      - The controllers and the env: controllers.md
      - Run folders, recordings, metrics: outputs.md
  - Configuration reference: configuration.md
  - Vision:
      - Measuring the flow from images: vision.md
      - The deck marking: deck_marking.md
  - At sea:
      - Where camera-only landing breaks: at_sea_results.md
      - The world models: at_sea.md
      - Deck-relative guidance: guidance.md
  - Results and the paper:
      - Table I, reproduced: results.md
      - Baselines: baselines.md
      - Tuning: tuning.md
  - Performance: performance.md
  - Campaigns: campaigns.md
  - API:
      - Overview: api/index.md
      - mjland (the public API): api/mjland.md
      - mjland.config: api/config.md
      - mjland.sim: api/sim.md
      - mjland.sensing: api/sensing.md
      - mjland.estimation: api/estimation.md
      - mjland.koopman: api/koopman.md
      - mjland.control: api/control.md
      - mjland.guidance: api/guidance.md
      - mjland.results: api/results.md
      - mjland.recording: api/recording.md
      - mjland.campaigns: api/campaigns.md
      - mjland.bench: api/bench.md
      - mjland.process: api/process.md
      - mjland.cli: api/cli.md

site_name: roadtrain
site_description: Vehicle dynamics, performance-based standards and traffic situation prediction for long heavy vehicle combinations
repo_url: https://example.invalid/roadtrain
theme:
  name: material
  features: [navigation.sections, content.code.copy]
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
  - pymdownx.superfences
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
nav:
  - Home: index.md
  - Tutorials:
      - A first campaign: tutorials/campaign.md
      - Reports and the demo: tutorials/report.md
  - How-to:
      - Run a campaign on a Dask cluster: howto/dask.md
      - Export a drive to CommonRoad: howto/commonroad.md
      - Run the TSP safety campaign: howto/tsp-safety-campaign.md
  - Theory:
      - Equations and sign conventions: theory.md
      - PBS standards and clauses: pbs.md
      - Model validity: model_validity.md
      - Two-track model: two_track.md
      - Road: road.md
      - Traffic: traffic.md
      - Driver: driver.md
  - Design:
      - Design rules: design.md
      - Architecture: architecture.md
  - API reference: api.md
  - Changelog: changelog.md

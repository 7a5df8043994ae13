# The documentation site: `make docs` builds it into site/ (offline: no plugin or theme asset
# is fetched from the network at build or view time), `mkdocs build --strict` runs in `make test`.
site_name: twistbeam
site_description: Design the torsion (twist) beam of a rear suspension
docs_dir: docs
site_dir: site
strict: true

theme:
  name: material
  # No web fonts: the system fonts are used, nothing is fetched from a font service.
  font: false
  features:
    - navigation.sections
    - navigation.indexes
    - search.highlight

# Only the built-in (local, offline) search and mkdocstrings. Material's `privacy` and `social`
# plugins are deliberately not listed (they download assets / render cards through the network).
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            show_submodules: true
            show_source: false
            show_root_heading: false
            members_order: source
            docstring_style: google
            heading_level: 2
            merge_init_into_class: true
            show_if_no_docstring: false
            filters: ["!^_"]

markdown_extensions:
  - tables
  - toc:
      permalink: true
  - admonition
  - pymdownx.superfences
  - pymdownx.details

validation:
  nav:
    omitted_files: info
  links:
    not_found: warn
    anchors: warn
    absolute_links: info
    unrecognized_links: warn

# a generated report whose figures are not in git (they are rebuilt by the command in
# docs/stability.md); its picks.json and case.toml stay in git
exclude_docs: |
  results/lightweight_buckling/report.md

nav:
  - Home: index.md
  - Results and accuracy: accuracy.md
  - Conventions: conventions.md
  - Metrics: metrics.md
  - Theory as implemented:
      - Cross-section: section.md
      - Section families: families.md
      - Materials: materials.md
      - Shell FE virtual tests: fe.md
      - Lumped-compliance model: lumped.md
      - Beam stress: stress.md
      - Beam-end junction and weld: junction.md
      - Fatigue: fatigue.md
      - Stability and abuse: stability.md
      - Suspension and K&C: suspension.md
      - Surrogate: surrogate.md
      - Optimisation: optimisation.md
  - Using it:
      - Your own vehicle: vehicle.md
      - Batch mode: batch.md
      - Cluster: cluster.md
      - ADAMS export: export.md
      - Correlation with measured K&C: correlation.md
      - Web app: webapp.md
      - "Robustness: limits, journals": robustness.md
  - Validation:
      - Validation studies: validation.md
      - Synthetic correlation report: results/correlation_synthetic/fitted_correlation/correlation.md
      - Junction mesh study: junction_study.md
      - Weld-toe hot spot vs full FE: junction_validation.md
      - Fatigue study: results/validation_fatigue/fatigue_study.md
      - Surrogate validation: results/validation_surrogate/report.md
      - Surrogate error vs training-set size: results/validation_density/report.md
      - Second vehicle: results/validation_estate/report.md
      - Suspension, light design: results/validation_light/validation_suspension.md
      - Suspension, heavy design: results/validation_heavy/validation_suspension.md
      - Suspension, baseline: results/validation_baseline/validation_suspension.md
      - Suspension, second vehicle: results/validation_estate/suspension/validation_suspension.md
  - Results:
      - Lightweight case: results/lightweight/report.md
      - Lightweight case with the fatigue constraint: results/lightweight_fatigue/report.md
      - Its picks' fatigue by their own junction FE: results/lightweight_fatigue/fatigue_verification.md
      - The stress-and-fatigue run's picks verified by their own FE: results/lightweight_verify/verification.md
      - Paper case: results/paper/report.md
      - Axle case: results/axle/report.md
      - Paper case with layout: results/paper_layout/report.md
      - Second vehicle, lightweight: results/estate_lightweight/report.md
  - Performance: performance.md
  - Decisions: decisions.md
  - Development: development.md
  - API reference:
      - api/index.md
      - api/section.md
      - api/sections.md
      - api/design.md
      - api/mesh.md
      - api/fe.md
      - api/lumped.md
      - api/mbs.md
      - api/report.md
      - api/fatigue.md
      - api/suspension.md
      - api/vehicle.md
      - api/reference.md
      - api/surrogate.md
      - api/optimise.md
      - api/batch.md
      - api/export.md
      - api/webapp.md
      - api/cli.md
      - api/io.md
      - api/schema.md
      - api/errors.md
      - api/metrics.md
      - api/codehash.md
      - api/executor.md
      - api/progress.md
      - api/interrupt.md

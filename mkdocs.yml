# The documentation site: `make docs` builds it into site/ (mkdocs build --strict).
site_name: perlin-rl
site_description: Perlin noise as a drop-in replacement for the white noise of Gaussian policies.
docs_dir: docs
exclude_docs: /griffe_extensions.py
strict: true
validation:
  links:
    # docs/*.md link repository files outside docs/ (experiments/*.yaml), which resolve on the
    # repository but not in the site; tests/test_docs.py checks every relative link against
    # the repository instead.
    not_found: info

theme:
  name: material
  font: false  # the system fonts: the site makes no request to a font server
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy

plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            extensions:
              - griffe_pydantic:  # the configs' fields, with their defaults
                  schema: false
              - docs/griffe_extensions.py:PydanticInit
            docstring_style: sphinx
            show_submodules: true  # a package page lists every module, new ones included
            members_order: source
            show_root_heading: true
            heading_level: 1  # the package is the page's title
            show_source: false
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: false
            filters: ["!^_"]
            show_if_no_docstring: true  # every public name, documented or not

markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true

nav:
  - Home: index.md
  - Guides:
      - Noise processes and metrics: noise.md
      - Stable-Baselines3 and the RL Zoo: sb3.md
      - sbx, Stable-Baselines in JAX: sbx.md
      - Coming from pink-noise-rl: pink_noise_rl.md
      - Environments and presets: envs.md
      - Sweeps and reports: harness.md
      - JAX noises and the many-seed trainer: jax.md
      - Architecture: architecture.md
  - Examples: examples.md
  - Results:
      - What we reproduced: results.md
      - Benchmarks: benchmarks.md
  - API reference:
      - perlin_rl.noise: api/noise.md
      - perlin_rl.metrics: api/metrics.md
      - perlin_rl.sb3: api/sb3.md
      - perlin_rl.envs: api/envs.md
      - perlin_rl.figures: api/figures.md
      - perlin_rl.experiments: api/experiments.md
      - perlin_rl.jax: api/jax.md
      - perlin_rl.sbx: api/sbx.md
      - perlin_rl.zoo: api/zoo.md

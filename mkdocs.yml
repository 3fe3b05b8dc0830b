site_name: navbench
site_description: Learned policies against classical planners on the same 2-D maps, with honest statistics.
repo_url: ""
docs_dir: docs
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            heading_level: 2
            members_order: source
not_in_nav: |
  results/**
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - The environment: environment.md
  - Methods:
      - methods/index.md
      - astar: methods/astar.md
      - optimal: methods/optimal.md
      - lattice: methods/lattice.md
      - rrt: methods/rrt.md
      - rrtconnect: methods/rrtconnect.md
      - rrtstar: methods/rrtstar.md
      - informed_rrtstar: methods/informed_rrtstar.md
      - bitstar: methods/bitstar.md
      - prmstar: methods/prmstar.md
      - astar_replan: methods/astar_replan.md
      - dstar_lite: methods/dstar_lite.md
      - dwa: methods/dwa.md
      - orca_robot: methods/orca_robot.md
      - social_force_robot: methods/social_force_robot.md
      - mppi: methods/mppi.md
      - ppo: methods/ppo.md
      - recurrent_ppo: methods/recurrent_ppo.md
      - ppo_crowd: methods/ppo_crowd.md
      - ppo_crowd_states: methods/ppo_crowd_states.md
      - ppo_crowd_attention: methods/ppo_crowd_attention.md
      - ppo_barn: methods/ppo_barn.md
      - a2c: methods/a2c.md
      - dqn: methods/dqn.md
      - sac: methods/sac.md
      - td3: methods/td3.md
  - Conditions: conditions.md
  - Metrics: metrics.md
  - The report: report.md
  - File formats: formats.md
  - The results schema: results.md
  - Comparing runs: store.md
  - Benchmark files: benchmark-files.md
  - Training and the shipped models: training.md
  - Plug-ins: plugins.md
  - Speed: speed.md
  - Testing: testing.md
  - Releasing: releasing.md
  - Design: design.md
  - API: api.md
  - Experiments:
      - experiments/index.md
      - The first learned policy (2026-12-13): experiments/2026-12-13-first-policy.md
      - Robustness curves (2026-12-14): experiments/2026-12-14-robustness.md
      - Memory, LSTM against MLP (2026-12-15): experiments/2026-12-15-memory.md
      - The oscillation cost and the training seeds (2026-12-17): experiments/2026-12-17-oscillation-and-seeds.md
      - The replanners (2026-12-17): experiments/2026-12-17-replanners.md
      - Speed (2026-12-17): experiments/2026-12-17-speed.md
      - The test ranges' reuse (2026-12-24): experiments/2026-12-24-test-range-reuse.md
      - The robot's velocity, told to the crowd (2026-12-25): experiments/2026-12-25-robot-velocity.md

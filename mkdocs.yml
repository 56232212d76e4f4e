site_name: MorphoMove
site_description: Bi-modal (walk / fly) path planning, canter-gait locomotion, MPC path following and a MuJoCo digital twin for the MorphoGear multi-limb UAV
docs_dir: docs
strict: true
exclude_docs: |
  _hooks/
hooks:
  - docs/_hooks/sphinx_roles.py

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
  - pymdownx.superfences:  # mermaid diagrams (the ROS 2 node graph) drawn by mkdocs-material
      custom_fences:
        - name: mermaid
          class: mermaid
          format: !!python/name:pymdownx.superfences.fence_code_format
  - pymdownx.snippets:  # the extending page includes its code from the tests that run it
      base_path: ["."]
      check_paths: true
      dedent_subsections: true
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
            show_source: false
            separate_signature: true
            show_signature_annotations: true
            show_root_heading: false
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2

validation:
  nav:
    omitted_files: warn
    not_found: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn

nav:
  - Home: index.md
  - User guide:
      - Command line: guide/cli.md
      - Scenario files: guide/scenarios.md
      - Outputs: guide/outputs.md
      - Python API: guide/python.md
      - Batches and sweeps: guide/batch.md
      - How to extend: guide/extending.md
      - Recording: guide/recording.md
  - Running on the robot:
      - The graph and the robot node: guide/ros2.md
      - The follower: guide/ros2-follower.md
      - The flight node: guide/ros2-flight.md
      - The mission over ROS 2: guide/ros2-mission.md
  - Models:
      - Canter gait and inverse kinematics: models/gait.md
      - Stepping model: models/stepping.md
      - MPC path follower: models/mpc.md
      - Kinematic plant: models/kinematic-plant.md
      - MuJoCo digital twin: models/twin.md
      - Servo models and robot profiles: models/servo.md
      - Contacts and the physics solver: models/contacts.md
      - Flight: models/flight.md
      - Flight dynamics and NMPC: models/flight-mpc.md
      - Sensing and state estimation: models/sensing.md
      - Sampling-based aerial planning: models/aerial-planning.md
      - Energy, planning and replanning: models/energy.md
  - Results:
      - Paper experiments: results/paper.md
      - The twin's error budget: results/twin.md
      - Variance decomposition: results/decomposition.md
      - Estimator robustness: results/estimator-robustness.md
      - Contact convergence study: results/contacts.md
      - Flight experiments: results/flight.md
      - Benchmarks: results/benchmarks.md
      - Missions: results/missions.md
      - The MX-106 gain tuning: results/servo-gain.md
      - Servo assumptions, sensitivity: results/servo-sensitivity.md
  - Architecture: architecture.md
  - API reference:
      - Overview: reference/index.md
      - mission.runner: reference/runner.md
      - mission.results: reference/results.md
      - mission.sensing: reference/sensing.md
      - planning.base: reference/planning-base.md
      - planning.plan: reference/planning-plan.md
      - control.base: reference/control-base.md
      - control.commands: reference/control-commands.md
      - sim.plant: reference/sim-plant.md
      - sim.registry: reference/sim-registry.md
      - world.scenario: reference/world-scenario.md
      - robot: reference/robot.md
      - registry: reference/registry.md
